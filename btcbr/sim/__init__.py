"""The PyBullet house and the robot in it: `PyBulletRobot` implements `btcbr.core.robot.Robot`.

    from btcbr.sim import PyBulletRobot, load_world
    robot = PyBulletRobot(world_path=None, seed=0, faults="vision_near=1x")
    h = robot.start("look", target="coke", field="far")
    while robot.poll(h).state is State.RUNNING:
        robot.advance()          # one tick = 0.1 s = 24 physics steps of 1/240 s

Worlds are TOML files (`btcbr/sim/worlds/`, format in `btcbr.sim.world`); faults are described in
`btcbr.sim.faults`. The names load on first use, so reading `btcbr.sim.faults` does not start
PyBullet.
"""

from typing import TYPE_CHECKING

from btcbr.core import lazy

if TYPE_CHECKING:
    from btcbr.sim.faults import FAULTS, FaultInjector, parse_faults
    from btcbr.sim.robot import PHYSICS_STEPS_PER_TICK, PyBulletRobot
    from btcbr.sim.snapshot import WorldSnapshot
    from btcbr.sim.world import DEFAULT_WORLD, WORLDS_DIR, World, load_world

__getattr__, __dir__ = lazy.exports(__name__, {
    "faults": ("FAULTS", "FaultInjector", "parse_faults"),
    "robot": ("PHYSICS_STEPS_PER_TICK", "PyBulletRobot"),
    "snapshot": ("WorldSnapshot",),
    "world": ("DEFAULT_WORLD", "WORLDS_DIR", "World", "load_world"),
})

__all__ = ["DEFAULT_WORLD", "FAULTS", "PHYSICS_STEPS_PER_TICK", "WORLDS_DIR", "FaultInjector",
           "PyBulletRobot", "World", "WorldSnapshot", "load_world", "parse_faults"]
