#!/usr/bin/env python3
"""Generate the tiny Qwen2/Qwen3 byte-level BPE tokenizer fixture for crates/model (run once;
the output is committed).

Writes `crates/model/tests/fixtures/qwen3_vl_tiny_odg/`:

- `tokenizer.json`: a byte-level BPE trained here with Hugging Face `tokenizers` on a small
  corpus of grasp instructions, with Qwen2's pipeline (the one Qwen2, Qwen2.5, Qwen3 and
  Qwen3-VL ship): NFC normaliser; pre-tokenizer `Split(<Qwen2 regex>, isolated)` then
  `ByteLevel(add_prefix_space=False, use_regex=False)`; BPE without unk token or byte
  fallback; Qwen's special tokens (`<|endoftext|>`, `<|im_start|>`, `<|im_end|>`,
  `<|vision_start|>`, `<|vision_end|>`, `<|vision_pad|>`, `<|image_pad|>`, `<|video_pad|>`)
  as added tokens after the BPE vocabulary, as in Qwen's own file;
- `tokenizer_golden.json`: texts and the ids `tokenizers` gives them (the Rust parity test is
  `data::bpe::tests::matches_hf_tokenizers_on_the_fixture`), and the Qwen3-VL prompt for three
  images and an instruction, image pads expanded, with its ids;
- `config.json` + `model.safetensors`: the tiny random Qwen3-VL of `qwen3_vl_tiny/` (made by
  `scripts/qwen3_vl_fixture.py` with transformers) with the text vocabulary resized to this
  tokenizer (`vocab_size` 512, new seeded `embed_tokens` rows) and the special token ids set
  to the tokenizer's, so that an `OdgModel` can run on it end to end
  (`model::tests::qwen3_vl_odg_model_*`). No parity claim rests on these weights: the port's
  parity with transformers is tested on `qwen3_vl_tiny/`.

    python3 -m venv /tmp/h8-venv
    /tmp/h8-venv/bin/pip install tokenizers==0.23.3 safetensors==0.8.0 numpy==2.4.6
    /tmp/h8-venv/bin/python scripts/qwen3_tokenizer_fixture.py
"""
import json
import pathlib

import numpy as np
from safetensors.numpy import load_file, save_file
from tokenizers import AddedToken, Regex, Tokenizer, decoders, models, normalizers
from tokenizers import pre_tokenizers, processors, trainers

ROOT = pathlib.Path(__file__).resolve().parent.parent
FIXTURES = ROOT / "crates" / "model" / "tests" / "fixtures"
SOURCE = FIXTURES / "qwen3_vl_tiny"
OUT = FIXTURES / "qwen3_vl_tiny_odg"

# Qwen2's pre-tokenizer pattern (its tokenizer.json `pre_tokenizer.pretokenizers[0].pattern`).
QWEN2_PATTERN = (
    r"(?i:'s|'t|'re|'ve|'m|'ll|'d)|[^\r\n\p{L}\p{N}]?\p{L}+|\p{N}"
    r"| ?[^\s\p{L}\p{N}]+[\r\n]*|\s*[\r\n]+|\s+(?!\S)|\s+"
)
SPECIAL_TOKENS = [
    "<|endoftext|>",
    "<|im_start|>",
    "<|im_end|>",
    "<|vision_start|>",
    "<|vision_end|>",
    "<|vision_pad|>",
    "<|image_pad|>",
    "<|video_pad|>",
]
BPE_VOCAB = 480
MODEL_VOCAB = 512

VERBS = ["grasp", "pick up", "hold", "lift", "hand over", "pour with", "use", "open", "press"]
OBJECTS = [
    "the mug", "a knife", "the bottle", "the kettle", "scissors", "the drill", "a spray bottle",
    "the camera", "the hammer", "a cup", "the teapot", "the headphones", "a banana",
]
HOW = [
    "by the handle", "from the side", "firmly", "gently", "so that I can take it",
    "without touching the blade", "to drink", "and don't spill", "with your fingertips", "",
]
GENERIC = [
    "The robot's hand closes around the object; it's stable now.",
    "Use the tool: press the trigger twice, then release it.",
    "I'm sure they'll like it, we've tested 12 grasps (and 3 failed).",
    "Numbers like 2048 points, 0.1 m radii and 31-D actions.",
    "Line one\nLine two\n\n  indented line\twith a tab",
]


def corpus():
    lines = []
    for v in VERBS:
        for o in OBJECTS:
            for h in HOW:
                lines.append(f"{v.capitalize()} {o} {h}".strip() + ".")
    return lines + GENERIC * 20


def train():
    tok = Tokenizer(models.BPE(unk_token=None, byte_fallback=False))
    tok.normalizer = normalizers.NFC()
    tok.pre_tokenizer = pre_tokenizers.Sequence(
        [
            pre_tokenizers.Split(Regex(QWEN2_PATTERN), behavior="isolated", invert=False),
            pre_tokenizers.ByteLevel(add_prefix_space=False, trim_offsets=False, use_regex=False),
        ]
    )
    tok.decoder = decoders.ByteLevel()
    tok.post_processor = processors.ByteLevel(trim_offsets=False)
    trainer = trainers.BpeTrainer(
        vocab_size=BPE_VOCAB,
        min_frequency=2,
        initial_alphabet=pre_tokenizers.ByteLevel.alphabet(),
        show_progress=False,
    )
    tok.train_from_iterator(corpus(), trainer)
    tok.add_special_tokens(
        [AddedToken(t, special=True, normalized=False) for t in SPECIAL_TOKENS]
    )
    return tok


def chat_prompt(instruction: str, image_tokens: list[int]) -> str:
    """The Qwen3-VL-Instruct chat template for one user turn of images then text, with the
    generation prompt (no system turn), and the processor's expansion of each
    `<|image_pad|>` into one pad per merged patch."""
    images = "".join(
        "<|vision_start|>" + "<|image_pad|>" * n + "<|vision_end|>" for n in image_tokens
    )
    return f"<|im_start|>user\n{images}{instruction}<|im_end|>\n<|im_start|>assistant\n"


GOLDEN_TEXTS = [
    "Grasp the mug by the handle.",
    "hand over a knife without touching the blade",
    "  two leading spaces, trailing spaces   ",
    "I'M sure it's fine; they'll see. We've DONE it'd",
    "Numbers: 2048, 0.1 and 3.14159 — 31-D actions!!!\n\n",
    "Line one\r\nLine two\n\n  indented\twith\ttabs \n",
    "Café, naïve, Ünïcödé; 你好世界; Ελληνικά; emoji 🤖🖐️",
    "unseen words: xylophone quokka zygote",
    "<|im_start|>user\nPour<|im_end|>\n<|im_start|>assistant\n",
    "a<|image_pad|><|image_pad|>b<|vision_start|>c<|vision_end|>",
    "?!...\"quotes\" (parens) [brackets] {braces} $100 #tag @user",
    "",
    " ",
    "\n",
    "ﬁne ligature and combining e\u0301 accent",
]


def main():
    tok = train()
    OUT.mkdir(parents=True, exist_ok=True)
    tok.save(str(OUT / "tokenizer.json"))
    ids_of = {t: tok.token_to_id(t) for t in SPECIAL_TOKENS}
    assert max(ids_of.values()) < MODEL_VOCAB, ids_of

    golden = {"texts": [], "prompt": None}
    for text in GOLDEN_TEXTS:
        golden["texts"].append({"text": text, "ids": tok.encode(text).ids})
    # Three 16 x 16 views of the tiny model: 4 x 4 patches of 4 px, merged 2 x 2 -> 4 tokens.
    instruction = "Hand over the knife by the handle."
    prompt = chat_prompt(instruction, [4, 4, 4])
    golden["prompt"] = {
        "instruction": instruction,
        "image_tokens": [4, 4, 4],
        "text": prompt,
        "ids": tok.encode(prompt).ids,
    }
    golden["special_tokens"] = ids_of
    (OUT / "tokenizer_golden.json").write_text(json.dumps(golden, indent=1, ensure_ascii=False))

    config = json.loads((SOURCE / "config.json").read_text())
    config["text_config"]["vocab_size"] = MODEL_VOCAB
    config["image_token_id"] = ids_of["<|image_pad|>"]
    config["video_token_id"] = ids_of["<|video_pad|>"]
    config["vision_start_token_id"] = ids_of["<|vision_start|>"]
    config["vision_end_token_id"] = ids_of["<|vision_end|>"]
    (OUT / "config.json").write_text(json.dumps(config, indent=2) + "\n")
    weights = load_file(str(SOURCE / "model.safetensors"))
    name = "model.language_model.embed_tokens.weight"
    rng = np.random.default_rng(0)
    weights[name] = (0.2 * rng.standard_normal((MODEL_VOCAB, weights[name].shape[1]))).astype(
        np.float32
    )
    save_file(weights, str(OUT / "model.safetensors"), metadata={"format": "pt"})
    print(f"wrote {OUT}: {tok.get_vocab_size()} tokens, specials {ids_of}")


if __name__ == "__main__":
    main()
