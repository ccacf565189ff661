"""What the course gives: everything in ``lib/`` that the student does not edit.

The student writes the handout's functions in ``lib/rotations.py``,
``lib/segments.py`` and ``lib/joints.py``; this package reads the data, checks
inputs, draws the figures and players, and runs the self-check.  Nothing here
computes what the homework asks for (a joint matrix, Euler angles of a matrix,
a static matrix, where the largest difference is): where a given function needs
one, it calls the student's.

Modules
-------
anatomy         sides, segments, joints, their course names and clinical signs
limbs           one side's four segment frames (calls the student's ``Coord*``)
checks          input validation: shapes, finiteness, orthonormality
rotation_tools  sequences, gimbal-lock tolerance and warning, wrap180
trig            a vectorised two-argument arctangent
mocap           reading C3D trials (ezc3d), force plates, gait cycles
events          foot strikes from the markers (Zeni et al. 2008)
plots           the figures of the notebooks
views3d         3-D views of rotations and of the subject
interactive     sliders and players (ipywidgets; HTML players for the site)
jcs             the Joint Coordinate System of Grood & Suntay (notebook 05; the instructor's only)
sensitivity     how marker placement moves the knee angles (notebook 05)
course          the assignment as data, read with ``course.toml``
catalogue       the checks: their data, their judges, their diagnoses
mistakes        diagnoses that are reproductions: the digests of the modelled mistakes' results
selfcheck       ``check("Rot2Ang")`` and ``make check``
submission      ``make submit``
nbrun           executing a notebook with a time limit
"""
