"""Chapter 4 of the thesis as a toolkit: thresholds from camera, resolution and lab data.

- `resolution`: maximum viewing distance for a 3D resolution (eq. 4.1, 4.2);
- `ambiguity`: minimum relative view angle from localisation precision (§4.4.4, Table 4.2);
- `coverage`: feature matching against relative angles (eq. 4.3, 4.4, Table 4.1);
- `detectability`: absolute illumination limits from detection rates (§4.4.2, Fig. 4.16);
- `calculator`: all of them from one set of inputs; `sitefill`: into a site file.

Pure numpy/scipy; nothing here renders (the in-silico lab lives in `pvt_rover_sim.lab`
and imports its renderer lazily).
"""
