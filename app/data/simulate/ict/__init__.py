"""Simulated people from the ICT Face Model Light (USC ICT, 2020; MIT licence).

A linear 3-D morphable face from light-stage scans: a generic neutral mesh,
100 identity modes and 57 expression shapes (ARKit names, the kit's FACS
mapping).  What lives here:

* ``basis.py``: the linear model (any set of rows: the full mesh from
  ``../shared`` or the shipped extract in ``assets/ict-facekit/``) in the
  simulator's canonical frame;
* ``mesh.py``, ``table.py``: where face80's points lie on the mesh (one table,
  built once from the full mesh and shipped with the extract);
* ``facs.py``: action units as weights of the kit's shapes;
* ``person.py``: a 3-D person (identity + expression + pose), shared by the
  expression database and the renderer of the landmarker's training faces;
* ``database.py``: the simulated people who make the expressions.
"""
