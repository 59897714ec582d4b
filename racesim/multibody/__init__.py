"""The multibody layer: spatial algebra, joints, tabulated curves and kinematic trees of rigid bodies
with their dynamics algorithms (RNEA, CRBA, ABA), all CasADi expressions (issue [L]).

Verified against Pinocchio (``tests/multibody/test_against_pinocchio.py``) and by conservation of
energy and momentum (``tests/multibody/test_conservation.py``).
"""

from racesim.multibody.curves import Curve
from racesim.multibody.joints import CurveJoint, Fixed, FreeFlyer, Joint, Prismatic, Revolute
from racesim.multibody.spatial import Transform
from racesim.multibody.tree import Body, MultibodyTree, point_force

__all__ = [
    "Body",
    "Curve",
    "CurveJoint",
    "Fixed",
    "FreeFlyer",
    "Joint",
    "MultibodyTree",
    "Prismatic",
    "Revolute",
    "Transform",
    "point_force",
]
