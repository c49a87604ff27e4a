"""Environments of the paper, registered with gymnasium under the ``hirl/`` namespace."""

from gymnasium.envs.registration import register, registry

from .gridworld import GridWorldEnv, GridModel, parse_map

__all__ = ["GridWorldEnv", "GridModel", "parse_map"]


def _register(env_id: str, entry_point: str, **kwargs) -> None:
    # Importing twice (e.g. in a notebook reload) must not raise.
    if env_id not in registry:
        register(id=env_id, entry_point=entry_point, **kwargs)


_register("hirl/GridWorld-v0", "hirl.envs.gridworld:GridWorldEnv")

from .gridworlds import DOMAINS as GRID_DOMAINS, ENV_IDS as _GRID_IDS  # noqa: E402

for _name, _id in _GRID_IDS.items():
    _register(_id, "hirl.envs.gridworld:GridWorldEnv", kwargs=GRID_DOMAINS[_name])
_register("hirl/Parking-v0", "hirl.envs.parking:ParkingEnv", max_episode_steps=200,
          vector_entry_point="hirl.envs.parking:ParkingVectorEnv")
_register("hirl/ParkingPO-v0", "hirl.envs.parking:ParkingEnv", max_episode_steps=200,
          vector_entry_point="hirl.envs.parking:ParkingVectorEnv",
          kwargs={"observe_velocity": False})
# Acrobot and Pinball count their own 1000-step cap (max_steps), so no TimeLimit here.
_register("hirl/Acrobot-v0", "hirl.envs.acrobot:AcrobotEnv")
_register("hirl/Pinball-v0", "hirl.envs.pinball:PinballEnv")
