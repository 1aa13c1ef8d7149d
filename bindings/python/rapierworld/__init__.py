"""RapierWorld: Meta-World v3 drawer/window tasks on the rapier physics engine, in Rust, as
Gymnasium environments.

``import rapierworld`` registers:

- ``RapierWorld/drawer-open-v3``, ``RapierWorld/drawer-close-v3``, ``RapierWorld/window-open-v3``,
  ``RapierWorld/window-close-v3`` (max_episode_steps 500; kwargs module, reward_mode,
  terminate_on_success, render_mode, fingers, module_version, ...; a native vector entry point for
  ``gymnasium.make_vec``);
- the same tasks as ``-v2`` (module version 2), ``-v1`` (module version 1) and ``-v0`` (also the kinematic finger
  model): the defaults of the runs before module version 3 (``RapierWorldEnv``'s Version History);
- ``RapierWorld/MT1`` (kwargs env_name, seed): a drop-in for ``Meta-World/MT1``.
"""

from __future__ import annotations

import gymnasium

from . import _native, agents  # noqa: F401  (rapierworld.agents is part of the package's face)
from .envs import MAX_EPISODE_STEPS, RapierWorldEnv, RapierWorldMT1Env
from .errors import (
    EpisodeOver,
    InternalError,
    InvalidAction,
    InvalidArgument,
    PhysicsDiverged,
    RapierWorldError,
    ResetNeeded,
)
from .vector import RapierWorldVectorEnv

__version__ = _native.__version__
# The code this build is made from: git's commit and whether the code had uncommitted changes (None: built without git)
BUILD: dict = dict(commit=_native.BUILD_COMMIT, dirty={"true": True, "false": False}.get(_native.BUILD_DIRTY))

TASKS: tuple[str, ...] = tuple(_native.TASKS)
MODULES: tuple[str, ...] = tuple(_native.MODULES)
REWARD_MODES: tuple[str, ...] = tuple(_native.REWARD_MODES)
FINGER_MODELS: tuple[str, ...] = tuple(_native.FINGER_MODELS)  # the env's ``fingers`` (docs/design/physics.md)
DEFAULT_FINGERS: str = _native.DEFAULT_FINGERS  # the finger model of an env that names none
MODULE_VERSIONS: tuple[str, ...] = tuple(_native.MODULE_VERSIONS)  # the env's ``module_version`` (docs/design/rewards.md)
DEFAULT_MODULE_VERSION: str = _native.DEFAULT_MODULE_VERSION  # the module version of an env that names none


# The registered versions of the task ids and the defaults each gives the env: v0 the kinematic finger model and module
# version v1, v1 the compliant model, v2 also module version v2, v3 module version v3 (RapierWorldEnv's "Version
# History" says what each changed). Each keeps reproducing the runs made with it; a new default is a new version
# (python_tests/test_determinism.py checks that the latest gives the defaults).
ENV_VERSIONS: dict[int, dict[str, str]] = {
    0: {"fingers": "kinematic", "module_version": "v1"},
    1: {"fingers": "compliant", "module_version": "v1"},
    2: {"fingers": "compliant", "module_version": "v2"},
    3: {"fingers": "compliant", "module_version": "v3"},
}
ENV_VERSION: int = max(ENV_VERSIONS)


def env_id(task: str, version: int = ENV_VERSION) -> str:
    """The Gymnasium id of a task: ``env_id("drawer-open") == "RapierWorld/drawer-open-v3"``, the latest version
    (``version=0``, ``1`` or ``2``: the ids of the runs before module version v3, ``ENV_VERSIONS``)."""
    if version not in ENV_VERSIONS:
        raise InvalidArgument(f"unknown version {version!r} of the task ids: expected one of {sorted(ENV_VERSIONS)}")
    return f"RapierWorld/{task}-v{version}"


def scripted_action(task: str, obs, module: str | None = None, module_version: str = DEFAULT_MODULE_VERSION):
    """Meta-World's scripted controller for ``task`` (the reach controller for module "reach" of ``module_version``)."""
    return _native.scripted_action(task, obs, module, module_version)


def reach_point(task: str, obj, module_version: str = DEFAULT_MODULE_VERSION):
    """The reach module's target for ``task`` given the object point ``obj`` (obs[4:7]) in ``module_version``: where
    a successful reach ends, the centre of its 5 cm success ball (docs/design/rewards.md, "Modules")."""
    return _native.reach_point(task, obj, module_version)


def mt1_task_vectors(env_name: str, seed: int):
    """The 50 task vectors ``Meta-World/MT1`` builds for ``env_name`` and ``seed`` (50 × 3)."""
    return _native.mt1_task_vectors_for(env_name, seed)


def _register() -> None:
    for task in TASKS:
        for version, defaults in ENV_VERSIONS.items():
            if env_id(task, version) not in gymnasium.registry:
                gymnasium.register(
                    id=env_id(task, version),
                    entry_point="rapierworld.envs:task_env_from_make",
                    vector_entry_point="rapierworld.vector:RapierWorldVectorEnv",
                    max_episode_steps=MAX_EPISODE_STEPS,
                    # the episode length is max_episode_steps alone (envs.py, "Arguments"); the version's finger model
                    # and module version; id_task, the task the id names, so that a task keyword that contradicts the
                    # id is refused (envs.check_id_task)
                    kwargs={"task": task, "id_task": task, "horizon": None, **defaults},
                )
    if "RapierWorld/MT1" not in gymnasium.registry:
        gymnasium.register(
            id="RapierWorld/MT1",
            entry_point="rapierworld.envs:mt1_env_from_make",
            max_episode_steps=MAX_EPISODE_STEPS,
            kwargs={"horizon": None},
        )


_register()

__all__ = [
    "RapierWorldEnv",
    "RapierWorldMT1Env",
    "RapierWorldVectorEnv",
    "RapierWorldError",
    "InvalidAction",
    "InvalidArgument",
    "ResetNeeded",
    "EpisodeOver",
    "PhysicsDiverged",
    "InternalError",
    "TASKS",
    "MODULES",
    "REWARD_MODES",
    "FINGER_MODELS",
    "DEFAULT_FINGERS",
    "MODULE_VERSIONS",
    "DEFAULT_MODULE_VERSION",
    "env_id",
    "ENV_VERSION",
    "ENV_VERSIONS",
    "scripted_action",
    "reach_point",
    "mt1_task_vectors",
]
