"""Every skill of `btcbr.core.robot.SKILLS`, as generator methods `skill_<name>` of three
skill sets written against the robot's parts (`btcbr.sim.components`)."""

from btcbr.sim.skills.common import BadParam, Parts, SkillSet
from btcbr.sim.skills.manipulation import ManipulationSkills
from btcbr.sim.skills.movement import MovementSkills
from btcbr.sim.skills.perception import PerceptionSkills

SKILL_SETS: tuple[type[SkillSet], ...] = (MovementSkills, ManipulationSkills, PerceptionSkills)

__all__ = ["SKILL_SETS", "BadParam", "Parts", "SkillSet"]
