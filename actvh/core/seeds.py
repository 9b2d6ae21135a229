"""Seeds of an episode: SHA-256 mixes, stable across processes (unlike Python's salted ``hash``).

:func:`episode_seed` mixes the config's base seed, the run and the repetition -- not the policy: the
episodes of one (run, repetition) under different policies are a pair (or a set), and share every draw
up to the first policy call (the capture, the first completion), and after it the same random numbers
for the same labels (common random numbers), so their difference is the policies' and not the seeds'.
Every random draw of the episode (the capture, each completion, each policy call, each touch, each disc)
gets its own seed from it with :func:`sub_seed`, e.g. ``sub_seed(seed, "complete", k)``. The simulated episodes
(:mod:`actvh.episode.run`) and ``python -m actvh next-touch`` (:mod:`actvh.episode.next_touch`) use the same labels,
so a replayed episode draws the same numbers.

Every seed of the project is made here. The dataset's samples (:func:`dataset_seed`) and the grasp
trials (:func:`trial_seed`) keep the mixes they were first made with, a 32-bit SHA-256 and a CRC-32:
one mix for all three would change every dataset sample and grasp trial, so every published number.
"""

from __future__ import annotations

import hashlib
import zlib
from typing import Any


def stable_hash(*parts: Any) -> int:
    """A 63-bit integer from the string forms of ``parts`` (SHA-256; stable across processes)."""
    text = "\x1f".join(str(p) for p in parts)
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "little") >> 1


def episode_seed(base_seed: int, run: str, rep: int) -> int:
    """The seed of the episodes of one (run, repetition), from the config's base seed, the run and the
    repetition; the same for every policy (the module docstring says why)."""
    return stable_hash("pair", int(base_seed), run, int(rep))


def sub_seed(seed: int, *label: Any) -> int:
    """A 31-bit seed for one random draw of an episode (``label`` e.g. ``("touch", k, attempt)``)."""
    return stable_hash(seed, *label) % (2**31 - 1)


def dataset_seed(*parts: Any) -> int:
    """A 32-bit seed of a dataset draw (object, rotation label, base seed): SHA-256 of the parts
    joined by "/" (the dataset stage's mix, :func:`actvh.data.dataset.stable_seed`)."""
    digest = hashlib.sha256("/".join(str(p) for p in parts).encode()).digest()
    return int.from_bytes(digest[:4], "little")


def trial_seed(*parts: Any) -> int:
    """A reproducible 31-bit seed of a grasp trial from its labels (run, rep, method, touches): CRC-32."""
    return zlib.crc32("/".join(map(str, parts)).encode()) & 0x7FFFFFFF
