"""The episode: its config document, the turn loop, and branching from a recorded turn."""

from waa.episode.branch import branch_episode
from waa.episode.config import EpisodeConfig, ModelsConfig, PilotConfig, SkillsConfig
from waa.episode.loop import EpisodeResult, Restart, print_turn, run_episode

__all__ = [
    "EpisodeConfig",
    "EpisodeResult",
    "ModelsConfig",
    "PilotConfig",
    "Restart",
    "SkillsConfig",
    "branch_episode",
    "print_turn",
    "run_episode",
]
