#!/usr/bin/env python3
"""Generate the MiniLM parity fixture for crates/model (run once; the output is committed).

Uses Hugging Face transformers (PyPI) on the all-MiniLM-L6-v2 files that `bash scripts/setup`
installs in .deps/minilm: tokenizer ids, a slice of the last hidden states, and the
sentence-transformers embedding (attention-masked mean pooling + L2 normalisation).

    python3 -m venv /tmp/model-venv && /tmp/model-venv/bin/pip install torch transformers
    /tmp/model-venv/bin/python scripts/model_minilm_golden.py
"""
import json
import pathlib

import torch
from transformers import AutoModel, AutoTokenizer

ROOT = pathlib.Path(__file__).resolve().parent.parent
MODEL_DIR = ROOT / ".deps" / "minilm"
OUT = ROOT / "crates" / "model" / "tests" / "fixtures" / "minilm_golden.json"

SENTENCES = [
    "Pour tea from the teapot.",
    "Hand the knife over safely, holding it by the blade!",
    "Grasp the mug's handle (the RED one) and lift it.",
    "Café-style: squeeze the lemon",
]


def main():
    tok = AutoTokenizer.from_pretrained(MODEL_DIR)
    model = AutoModel.from_pretrained(MODEL_DIR).eval()
    enc = tok(SENTENCES, padding=True, truncation=True, max_length=64, return_tensors="pt")
    with torch.no_grad():
        hidden = model(**enc).last_hidden_state
    mask = enc["attention_mask"].unsqueeze(-1).float()
    pooled = (hidden * mask).sum(1) / mask.sum(1).clamp(min=1e-9)
    emb = torch.nn.functional.normalize(pooled, p=2, dim=1)
    cases = []
    for i, s in enumerate(SENTENCES):
        n = int(enc["attention_mask"][i].sum())
        cases.append({
            "text": s,
            "token_ids": enc["input_ids"][i, :n].tolist(),
            # First 3 tokens x first 16 features of the last hidden state.
            "hidden_head": [[round(float(v), 6) for v in hidden[i, t, :16]] for t in range(3)],
            "embedding": [round(float(v), 6) for v in emb[i]],
        })
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps({
        "model": "sentence-transformers/all-MiniLM-L6-v2",
        "generator": "scripts/model_minilm_golden.py (transformers)",
        "max_length": 64,
        "cases": cases,
    }, indent=1))
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
