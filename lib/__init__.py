"""Course workbook library for HW2 of Human Motion Analysis (3-D rotations and joint angles).

Modules
-------
rotations
    The handout's rotation functions (``RotFormula``, ``Ang2Rot``, ``Rot2Ang``,
    ``RotAngConvert``, ``RotAngConvFix``, ``JointAngOffset``) and gimbal-lock tools.
checks
    Input validation shared by the modules: shapes, finiteness, orthonormality.
"""

__version__ = "0.1.0"
