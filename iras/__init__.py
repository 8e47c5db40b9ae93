"""iras: a re-implementation of IRAS, the integrated robotic assembly system of Tung & Kak
(IEEE Trans. Robotics and Automation, 1996).

Layers (see ``docs/architecture.md``): ``geometry`` (floor), ``kinematics``, ``sim``,
``logic`` (the SWI-Prolog bridge), ``planning``, ``execution``, ``sensing``, ``cli``.
"""

from iras.errors import IrasError

__all__ = ["IrasError", "__version__"]
__version__ = "0.1.0"
