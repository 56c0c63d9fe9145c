"""torchnav: modular RL-based Object-Goal Navigation on TorchRL.

>>> import torchnav
>>> torchnav.__version__
'0.1.0'
"""

import gymnasium as _gym

__version__ = "0.1.0"

if "torchnav/ObjectNav-v0" not in _gym.registry:
    _gym.register(id="torchnav/ObjectNav-v0", entry_point="torchnav.sim.gym_env:ObjectNavGymEnv")
