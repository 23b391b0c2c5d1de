"""The whole suite runs on numba's JIT, whatever kernels the developer has built (tests/service/aot build
their own): a build left in ~/.cache must not change what the other tests exercise."""

from __future__ import annotations

import os
import tempfile

from auv_npc.service.aot.compiled import DIR_VARIABLE

os.environ[DIR_VARIABLE] = tempfile.mkdtemp(prefix="auv-npc-no-kernels-")
