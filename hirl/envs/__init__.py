"""The paper's environments registered with gymnasium under the ``hirl/`` namespace.

Registration only: the environments themselves live in :mod:`hirl.domains` (the entry
points below name them), so ``import hirl.envs`` is what ``gymnasium.make("hirl/...")``
needs and nothing imports an environment through here.
"""

from gymnasium.envs.registration import register, registry

from ..domains.gridworld.worlds import DOMAINS as GRID_DOMAINS, ENV_IDS as GRID_ENV_IDS

__all__ = []


def _register(env_id: str, entry_point: str, **kwargs) -> None:
    # Importing twice (e.g. in a notebook reload) must not raise.
    if env_id not in registry:
        register(id=env_id, entry_point=entry_point, **kwargs)


_GRID = "hirl.domains.gridworld.env:GridWorldEnv"
_PARKING = "hirl.domains.parking.env:ParkingEnv"
_PARKING_VEC = "hirl.domains.parking.env:ParkingVectorEnv"

_register("hirl/GridWorld-v0", _GRID)
for _name, _id in GRID_ENV_IDS.items():
    _register(_id, _GRID, kwargs=GRID_DOMAINS[_name])
_register("hirl/Parking-v0", _PARKING, max_episode_steps=200, vector_entry_point=_PARKING_VEC)
_register("hirl/ParkingPO-v0", _PARKING, max_episode_steps=200, vector_entry_point=_PARKING_VEC,
          kwargs={"observe_velocity": False})
# Acrobot and Pinball count their own 1000-step cap (max_steps), so no TimeLimit here.
_register("hirl/Acrobot-v0", "hirl.domains.acrobot.env:AcrobotEnv")
_register("hirl/Pinball-v0", "hirl.domains.pinball.env:PinballEnv")
