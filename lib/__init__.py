"""Course workbook library for HW2 of Human Motion Analysis (3-D rotations and joint angles).

The student's files (the homework; ``make submit`` hands them in)
-----------------------------------------------------------------
rotations
    The handout's rotation functions: ``RotFormula``, ``Ang2Rot``, ``Rot2Ang``,
    ``RotAngConvert``, ``RotAngConvFix``, ``JointAngOffset``.
segments
    HW1's segment frames: ``CoordPelvis``, ``CoordThigh``, ``CoordShank``,
    ``CoordFoot``, ``CoordG2L``, ``CoordL2G``.
joints
    The six joint matrices, the static ones, where an angle changes most:
    ``joint_rotations``, ``static_joint_rotations``, ``largest_difference``.

given
    Everything else, given by the course (data, checks, figures, players, the
    self-check): no need to open it.
"""

__version__ = "0.1.0"
