"""Every skill of `btcbr.core.robot.SKILLS`, as generators mixed into `PyBulletRobot`."""

from btcbr.sim.skills.base import BadParam, SkillBase
from btcbr.sim.skills.manipulation import ManipulationSkills
from btcbr.sim.skills.movement import MovementSkills
from btcbr.sim.skills.perception import PerceptionSkills


class Skills(MovementSkills, ManipulationSkills, PerceptionSkills):
    """All skills: `skill_<name>` for each name in SKILLS."""


__all__ = ["BadParam", "SkillBase", "Skills"]
