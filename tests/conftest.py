"""Hypothesis profiles.

* ``dev`` (default): random examples each run, so local runs keep exploring new inputs;
  a failure prints the seed and the falsifying example (add it as ``@example``).
* ``ci``: derandomized -- every CI run draws the same examples, so a landing cannot fail on
  an input no earlier run has seen.  Chosen by ``HYPOTHESIS_PROFILE=ci`` (``.ci/run`` sets it).
"""

import os

from hypothesis import settings

settings.register_profile("dev", print_blob=True)
settings.register_profile("ci", derandomize=True, print_blob=True, database=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))
