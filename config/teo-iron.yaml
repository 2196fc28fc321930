# TEO irons: CGDA's iron action (generalized from the demonstrations when they are there, the
# built-in descend-press-ascend action otherwise) executed online by OET, with real MuJoCo contact.
# npst daemon --config config/teo-iron.yaml   (keys under npst/teo/: iron, state, events, alive)
# npst iron --board 0.03,0,0 | --push 0,0,40 --duration 0.5 | --restart
# A key not given here keeps config/default.yaml's value; the Panda-only sections (robot.joints, policy,
# ...) are ignored in this mode. npst config show --config config/teo-iron.yaml prints what applies.

zenoh:
  listen: ["tcp/127.0.0.1:7447"]
  multicast_scouting: false

robot:
  name: teo
  model: teo

teo:
  scene: iron                      # the ironing board, the iron in the right hand, the wrist force sensor
  iron:
    board_centre: [0.35, -0.5, 0.18]   # top surface centre (m)
    board_half_size: [0.2, 0.2]

iron:
  seed: 0
  demonstrations: ../shared/data/cgda-icra2018
  max_board_shift: 0.1             # m per axis and message
  max_push_force: 80.0             # N per axis
  max_push_s: 2.0

cgda:                              # thesis values as defaults (see policies/cgda/config.py)
  optimizer:
    name: sst
  iron:
    force_scale: 300.0             # the fitness' dFz / 300
    target_force: 30.0
    t_min_s: 3.0
    localization_window: 2         # goals j..j+2
    seed_spread: 0.02              # IET's and OET's first population around the arm: sd per joint, share of its range (ours)

recording:
  rate_hz: 30.0
