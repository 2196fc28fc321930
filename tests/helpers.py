"""Shared builders for the tests: a control loop without transport, command payloads."""

from __future__ import annotations

import msgpack

from service.config import DaemonConfig
from service.control_loop import ControlLoop
from service.inbox import CommandInbox
from service.policy_stage import PolicyStage
from service.robots.ik import DifferentialIK
from service.robots.panda import MujocoPanda
from service.state import EventQueue


def build_loop(config: DaemonConfig | None = None) -> ControlLoop:
    config = config or DaemonConfig()
    dt = 1.0 / config.control.physics_rate_hz
    events = EventQueue()
    robot = MujocoPanda(config.robot, dt)
    ik = DifferentialIK(robot.model, robot.tcp_site_id, config.robot.joints, config.robot.ik, dt, config.robot.home)
    inbox = CommandInbox(config.robot.workspace, config.command, events)
    return ControlLoop(config, robot, ik, inbox, PolicyStage(config.policy, events), events)


def packed(position, **extra) -> bytes:
    return msgpack.packb({"pos": list(position), **extra})
