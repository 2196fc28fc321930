# TEO paints a 4 x 4 wall together with a person: CGDA's paint action executed online by OET.
# npst daemon --config config/teo-paint.yaml   (keys under npst/teo/: paint, state, events, alive)
# A key not given here keeps config/default.yaml's value; the Panda-only sections (robot.joints, policy,
# ...) are ignored in this mode. npst config show --config config/teo-paint.yaml prints what applies.

zenoh:
  listen: ["tcp/127.0.0.1:7447"]
  multicast_scouting: false

robot:
  name: teo
  model: teo

paint:
  seed: 0
  paint_check_every: 5              # physics ticks between two checks of what the tool painted
  max_cells_per_message: 256
  restart_when_done: false

cgda:                                # thesis values as defaults (see policies/cgda/config.py)
  optimizer:
    name: sst                        # sst | pso | affg_pso | fi_pso
  paint:
    plane_x: 0.6
    centres_y: [-0.11, -0.34, -0.57, -0.8]
    centres_z: [0.71, 0.58, 0.45, 0.32]
    cell_width: 0.23
    cell_height: 0.13
    threshold: 0.13

recording:
  rate_hz: 30.0
