#!/usr/bin/env python3
"""Generate the tiny Qwen3-VL parity fixture for crates/model (run once; the output is committed).

Builds a TINY randomly initialised Qwen3-VL with Hugging Face transformers (the reference
implementation, `models/qwen3_vl/modeling_qwen3_vl.py`), saves it the way Hugging Face saves
Qwen3-VL checkpoints (`config.json` + `model.safetensors`), and records one forward pass:

- `inputs.safetensors`: `pixel_values` [num_patches, C*T*P*P] (float32, the processor's layout),
  `image_grid_thw` [num_images, 3], `input_ids` [1, S], `mm_token_type_ids` [1, S] (int64);
- `outputs.safetensors`: `position_ids` [3, 1, S] (int64, from `get_rope_index`),
  `hidden_states` [L+1, 1, S, d] (float32; index 0 = the input embeddings after the image
  features are scattered in, index l = what HF's `output_hidden_states` gives for text layer
  l, the last one after the final RMSNorm), `image_embeds` [num_image_tokens, d] (the
  vision merger's output) and `deepstack_<k>` [num_image_tokens, d] (DeepStack merger k);
- `batch.safetensors`: a batch of two rows, the second LEFT-padded to the first one's length
  (`attention_mask` 0) with an image of 2 x 2 patches: `input_ids`, `attention_mask`,
  `mm_token_type_ids` [2, S], `pixel_values`, `image_grid_thw` (three images, row 0's first),
  `position_ids` [3, 2, S] and `hidden_states` [L+1, 2, S, d] (compare valid positions only);
- `processor.safetensors`: an RGB image in [0, 1] `image` [3, 8, 16] and the patches the
  Hugging Face Qwen2-VL/Qwen3-VL image processor makes of it (`patches` [8, 96]: normalised
  with mean = std = 0.5 as Qwen3-VL's preprocessor_config.json says, patch 4, merge 2,
  temporal patch 2; no resize).

Pinned versions (the fixture was made with exactly these; CPU torch from PyPI):

    python3 -m venv /tmp/model-venv
    /tmp/model-venv/bin/pip install torch==2.15.0 transformers==5.27.1 safetensors==0.8.0 pillow==13.0.0
    /tmp/model-venv/bin/python scripts/qwen3_vl_fixture.py

The fixture is a few hundred kB; the Rust test is `qwen3_vl::tests::hidden_states_match_hf`.
"""
import json
import pathlib

import torch
from safetensors.torch import save_file
from transformers import Qwen3VLConfig, Qwen3VLForConditionalGeneration
from transformers.models.qwen2_vl.image_processing_pil_qwen2_vl import Qwen2VLImageProcessorPil

ROOT = pathlib.Path(__file__).resolve().parent.parent
OUT = ROOT / "crates" / "model" / "tests" / "fixtures" / "qwen3_vl_tiny"

IMAGE_TOKEN = 100
VIDEO_TOKEN = 101
VISION_START = 98
VISION_END = 99


def tiny_config() -> Qwen3VLConfig:
    # head_dim 16 -> 8 rotary frequencies split T/H/W = 4/2/2 (interleaved: H at 1,4; W at 2,5).
    text = dict(
        vocab_size=128,
        hidden_size=64,
        intermediate_size=64,
        num_hidden_layers=3,
        num_attention_heads=4,
        num_key_value_heads=2,
        head_dim=16,
        hidden_act="silu",
        max_position_embeddings=512,
        rms_norm_eps=1e-6,
        rope_parameters={
            "rope_type": "default",
            "rope_theta": 5000000.0,
            "mrope_section": [4, 2, 2],
            "mrope_interleaved": True,
        },
        attention_bias=False,
        tie_word_embeddings=True,
    )
    vision = dict(
        depth=2,
        hidden_size=16,
        hidden_act="gelu_pytorch_tanh",
        intermediate_size=32,
        num_heads=2,
        in_channels=3,
        patch_size=4,
        spatial_merge_size=2,
        temporal_patch_size=2,
        out_hidden_size=64,
        # A 4 x 4 learned grid: both images below resample it bilinearly.
        num_position_embeddings=16,
        deepstack_visual_indexes=[0, 1],
    )
    return Qwen3VLConfig(
        text_config=text,
        vision_config=vision,
        image_token_id=IMAGE_TOKEN,
        video_token_id=VIDEO_TOKEN,
        vision_start_token_id=VISION_START,
        vision_end_token_id=VISION_END,
        tie_word_embeddings=True,
    )


def main():
    torch.manual_seed(0)
    config = tiny_config()
    model = Qwen3VLForConditionalGeneration(config).eval()
    # Random init leaves norms at 1 and some biases at 0: perturb every tensor so a wrong
    # mapping of any weight shows up in the hidden states.
    with torch.no_grad():
        for name, p in model.named_parameters():
            if name.endswith("norm.weight") or "norm" in name and name.endswith("weight"):
                p.copy_(1.0 + 0.1 * torch.randn_like(p))
            else:
                p.copy_(0.2 * torch.randn_like(p))

    # Two images: grid (t, h, w) in patches = (1, 4, 4) and (1, 2, 6) -> 4 and 3 merged tokens.
    grid_thw = torch.tensor([[1, 4, 4], [1, 2, 6]], dtype=torch.int64)
    vc = config.vision_config
    patch_len = vc.in_channels * vc.temporal_patch_size * vc.patch_size**2
    num_patches = int(grid_thw.prod(-1).sum())
    pixel_values = torch.randn(num_patches, patch_len)
    merge = vc.spatial_merge_size**2
    n_tok = [int(g.prod()) // merge for g in grid_thw]
    ids = (
        [5, 17, 33]
        + [VISION_START] + [IMAGE_TOKEN] * n_tok[0] + [VISION_END]
        + [7, 64]
        + [VISION_START] + [IMAGE_TOKEN] * n_tok[1] + [VISION_END]
        + [90, 12, 3, 45]
    )
    input_ids = torch.tensor([ids], dtype=torch.int64)
    mm_token_type_ids = (input_ids == IMAGE_TOKEN).to(torch.int64)

    with torch.no_grad():
        position_ids, _ = model.model.get_rope_index(
            input_ids, mm_token_type_ids=mm_token_type_ids, image_grid_thw=grid_thw
        )
        image_out = model.model.get_image_features(pixel_values, grid_thw, return_dict=True)
        out = model.model(
            input_ids=input_ids,
            pixel_values=pixel_values,
            image_grid_thw=grid_thw,
            mm_token_type_ids=mm_token_type_ids,
            output_hidden_states=True,
            use_cache=False,
        )
    hidden = torch.stack(out.hidden_states, dim=0).contiguous()
    assert hidden.shape[0] == config.text_config.num_hidden_layers + 1, hidden.shape
    # The last entry must be the final RMSNorm output (the reference we port).
    assert torch.allclose(hidden[-1], out.last_hidden_state), "last hidden state is not normed"

    OUT.mkdir(parents=True, exist_ok=True)
    model.save_pretrained(OUT, safe_serialization=True)
    for extra in ["generation_config.json"]:
        (OUT / extra).unlink(missing_ok=True)
    save_file(
        {
            "pixel_values": pixel_values.contiguous(),
            "image_grid_thw": grid_thw,
            "input_ids": input_ids,
            "mm_token_type_ids": mm_token_type_ids,
        },
        str(OUT / "inputs.safetensors"),
    )
    outputs = {
        "position_ids": position_ids.contiguous(),
        "hidden_states": hidden,
        "image_embeds": torch.cat(image_out.pooler_output, dim=0).contiguous(),
    }
    for k, feats in enumerate(image_out.deepstack_features):
        outputs[f"deepstack_{k}"] = torch.cat(feats, dim=0).contiguous()
    save_file(outputs, str(OUT / "outputs.safetensors"))
    # A batch: row 1 is shorter and left-padded (HF computes its positions over valid tokens).
    row1 = [9, VISION_START, IMAGE_TOKEN, VISION_END, 21, 22]
    pad = len(ids) - len(row1)
    batch_ids = torch.tensor([ids, [0] * pad + row1], dtype=torch.int64)
    batch_mask = torch.ones_like(batch_ids)
    batch_mask[1, :pad] = 0
    batch_grid = torch.tensor([[1, 4, 4], [1, 2, 6], [1, 2, 2]], dtype=torch.int64)
    batch_pixels = torch.cat([pixel_values, torch.randn(4, patch_len)], dim=0)
    batch_types = (batch_ids == IMAGE_TOKEN).to(torch.int64)
    with torch.no_grad():
        batch_pos, _ = model.model.get_rope_index(
            batch_ids,
            mm_token_type_ids=batch_types,
            image_grid_thw=batch_grid,
            attention_mask=batch_mask,
        )
        batch_out = model.model(
            input_ids=batch_ids,
            attention_mask=batch_mask,
            pixel_values=batch_pixels,
            image_grid_thw=batch_grid,
            mm_token_type_ids=batch_types,
            output_hidden_states=True,
            use_cache=False,
        )
    batch_hidden = torch.stack(batch_out.hidden_states, dim=0).contiguous()
    # Row 0 is the single-row case: batching must not change it.
    assert torch.allclose(batch_hidden[:, 0], hidden[:, 0], atol=1e-5)
    save_file(
        {
            "input_ids": batch_ids,
            "attention_mask": batch_mask,
            "mm_token_type_ids": batch_types,
            "pixel_values": batch_pixels.contiguous(),
            "image_grid_thw": batch_grid,
            "position_ids": batch_pos.contiguous(),
            "hidden_states": torch.nan_to_num(batch_hidden),
        },
        str(OUT / "batch.safetensors"),
    )

    # The processor's patch layout (no resize: the image is already a multiple of patch*merge).
    image = torch.rand(3, 8, 16)
    proc = Qwen2VLImageProcessorPil()
    normalised = ((image.numpy() - 0.5) / 0.5).astype("float32")
    patches, gh, gw = proc.patchify(normalised, patch_size=4, merge_size=2, temporal_patch_size=2)
    assert (gh, gw) == (2, 4)
    save_file(
        {"image": image.contiguous(), "patches": torch.from_numpy(patches.copy()).contiguous()},
        str(OUT / "processor.safetensors"),
    )
    summary = {
        "transformers": __import__("transformers").__version__,
        "torch": torch.__version__,
        "seq_len": len(ids),
        "num_patches": num_patches,
        "position_ids": position_ids[:, 0].tolist(),
    }
    (OUT / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(json.dumps(summary))
    for f in sorted(OUT.iterdir()):
        print(f.name, f.stat().st_size)


if __name__ == "__main__":
    main()
