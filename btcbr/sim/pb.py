"""PyBullet, imported once with its C-level build banner silenced."""

from btcbr.sim.quiet import quiet

with quiet():
    import pybullet
    import pybullet_data

p = pybullet
DATA_PATH = pybullet_data.getDataPath()

__all__ = ["p", "DATA_PATH"]
