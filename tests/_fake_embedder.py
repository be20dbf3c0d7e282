"""A sentence embedder with fixed similarities, for tests of the grounder without the model.

Every sentence gets a fixed pseudo-random unit vector of its own (from a hash of its
text; in 512 dimensions two such vectors have cosine |c| < 0.2 with overwhelming
probability), so a request fits exactly the phrase it repeats. `similar` sets chosen
cosines: {"cook eggs": [("fry an egg", 0.8)]} makes the first sentence's vector have
cosine 0.8 with the second's (to within about 0.05 when it is near several sentences,
whose own vectors are only nearly orthogonal).
"""
from __future__ import annotations

import hashlib
from typing import Mapping, Sequence

import numpy as np

DIM = 512


def _base(text: str) -> np.ndarray:
    seed = int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "little")
    v = np.random.default_rng(seed).standard_normal(DIM)
    return v / np.linalg.norm(v)


class FixedEmbedder:
    name = "fixed-similarities"

    def __init__(self, similar: Mapping[str, Sequence[tuple[str, float]]] | None = None):
        self.similar = dict(similar or {})
        self.calls: list[tuple[str, ...]] = []

    def vector(self, text: str) -> np.ndarray:
        if text not in self.similar:
            return _base(text)
        pairs = self.similar[text]
        near = np.stack([_base(t) for t, _ in pairs])
        cos = np.array([c for _, c in pairs])
        q, _ = np.linalg.qr(near.T)  # an orthonormal basis of the targets' span
        coef = np.linalg.lstsq(near @ q, cos, rcond=None)[0]  # cosines met exactly within that span
        inside = q @ coef
        own = _base(text)
        own = own - q @ (q.T @ own)
        own /= np.linalg.norm(own)
        return inside + np.sqrt(max(0.0, 1.0 - inside @ inside)) * own

    def encode(self, sentences: Sequence[str]) -> np.ndarray:
        self.calls.append(tuple(sentences))
        return np.stack([self.vector(s) for s in sentences]).astype(np.float32)
