"""Pilot distillation: traces -> SFT dataset -> LoRA adapter -> a served small pilot (paper sec. 3.3, app. F).

``export`` turns episode folders into a LLaMA-Factory / Hugging Face dataset, ``tiny`` builds
random-weight Qwen-VL models for smoke tests, ``trainer`` runs LoRA SFT with the loss on the
target tool call only, ``serve`` starts a kept OpenAI-compatible server on a local model folder.
Everything that needs torch/transformers (the ``[train]`` extra) is imported inside functions.
"""
