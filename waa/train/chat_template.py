"""waa's chat template: the one text a pilot is trained on and served with (Qwen's ChatML markup, our wording).

A model trained on one prompt text and served with another is prompted off its training data. LLaMA-Factory
renders its own tools block from a dataset's ``tools`` column ("# Tools", one ``{"type": "function", ...}`` per
line), a checkpoint's own template renders another, and waa's served template a third. So there is one
definition here, used three ways:

* :func:`tools_block` writes the tools block; ``waa sft export`` appends it to each example's system text
  and leaves the ShareGPT ``tools`` column out, so LLaMA-Factory (any of its Qwen templates) renders the
  system turn exactly as written, never a tools block of its own;
* :func:`chat_template` is the Jinja template built from the same pieces: for the same messages and tools
  it writes the same system turn (``tojson`` is ``json.dumps(..., ensure_ascii=False)``, as here);
* ``waa train`` installs it on the base model's processor and saves it with the adapter, so a served
  adapter (``transformers serve``, vLLM ``--chat-template``) prompts the model with the training text.

Variants differ only in the generation prompt: Qwen3.5 checkpoints think unless told not to, so their
variant opens the answer with an empty think block (the paper trains with thinking disabled; LLaMA-Factory's
``qwen3_5`` template with ``enable_thinking: false`` puts the same block in the prompt); Qwen2.5-VL and
Qwen3-VL (Instruct) have none (LLaMA-Factory ``qwen2_vl`` / ``qwen3_vl_nothink``).
"""

from __future__ import annotations

import json
from typing import Any

#: Opening of the tools block, right after the system text.
TOOLS_INTRO = (
    "\n\n# Functions\n\n"
    "Answer with exactly one function call when an action is needed. The functions are listed below,\n"
    "one JSON signature per line, between <tools> and </tools>:\n"
    "<tools>"
)
#: Close of the tools block: how a call is written (what :mod:`waa.models.tool_calls` parses).
TOOLS_OUTRO = (
    "\n</tools>\n\n"
    'Write each call as a JSON object with "name" and "arguments" between <tool_call> and </tool_call>:\n'
    "<tool_call>\n"
    '{"name": <function name>, "arguments": <arguments object>}\n'
    "</tool_call>"
)
#: The empty think block that opens an answer when thinking is disabled (Qwen3 / Qwen3.5, LLaMA-Factory).
EMPTY_THINK = "<think>\n\n</think>\n\n"

#: Template variants: ``chatml`` (no think block) and ``chatml_no_think`` (an empty think block opens the answer).
VARIANTS = ("chatml", "chatml_no_think")
#: Model types (``config.json``) whose checkpoints think by default: they get ``chatml_no_think``.
THINKING_MODEL_TYPES = ("qwen3_5", "qwen3_5_moe")
#: The LLaMA-Factory 0.9.5 settings, per checkpoint model type, under which it renders an export exactly as
#: waa's template variant for that model type does (checked with LLaMA-Factory itself, tests/train/test_parity.py).
LLAMAFACTORY_SETTINGS: dict[str, dict[str, Any]] = {
    "qwen2_5_vl": {"template": "qwen2_vl"},
    "qwen3_vl": {"template": "qwen3_vl_nothink"},
    "qwen3_5": {"template": "qwen3_5", "enable_thinking": False},
}


def tool_function(tool: dict[str, Any]) -> dict[str, Any]:
    """The function signature of an OpenAI-format tool (``{"type": "function", "function": {...}}``) or a bare one."""
    return tool["function"] if "function" in tool else tool


def tools_block(tools: list[dict[str, Any]]) -> str:
    """The tools block as :func:`chat_template` writes it after the system text (``""`` without tools)."""
    if not tools:
        return ""
    return TOOLS_INTRO + "".join("\n" + json.dumps(tool_function(t), ensure_ascii=False) for t in tools) + TOOLS_OUTRO


def variant_for(model_type: str | None) -> str:
    """The template variant of a checkpoint's ``model_type`` (a thinking family gets ``chatml_no_think``)."""
    return "chatml_no_think" if model_type in THINKING_MODEL_TYPES else "chatml"


def _literal(text: str) -> str:
    """``text`` as a Jinja string expression (JSON escapes read the same in Jinja's string literals)."""
    return "{{ " + json.dumps(text) + " }}"


def chat_template(variant: str = "chatml") -> str:
    """The Jinja chat template of ``variant`` (see the module docstring).

    Raises:
        ValueError: For an unknown variant.
    """
    if variant not in VARIANTS:
        raise ValueError(f"unknown template variant {variant!r}; choose one of {', '.join(VARIANTS)}")
    think = (
        "{%- if enable_thinking is not defined or enable_thinking is false -%}"
        + _literal(EMPTY_THINK)
        + "{%- endif -%}"
        if variant == "chatml_no_think"
        else ""
    )
    return (
        r"""{%- macro render(content) -%}
{%- if content is string -%}{{ content }}
{%- elif content is not none -%}
{%- for part in content -%}
{%- if part.type in ('image', 'image_url') -%}<|vision_start|><|image_pad|><|vision_end|>
{%- elif part.type == 'video' -%}<|vision_start|><|video_pad|><|vision_end|>
{%- elif part.type == 'text' -%}{{ part.text }}
{%- endif -%}
{%- endfor -%}
{%- endif -%}
{%- endmacro -%}
{%- set first_system = messages and messages[0].role == 'system' -%}
{%- if tools or first_system -%}
{{- '<|im_start|>system\n' -}}
{%- if first_system -%}{{- render(messages[0].content) -}}{%- endif -%}
{%- if tools -%}"""
        + _literal(TOOLS_INTRO)
        + r"""{%- for tool in tools -%}
{{- '\n' -}}{{- (tool.function if tool.function is defined else tool) | tojson -}}
{%- endfor -%}"""
        + _literal(TOOLS_OUTRO)
        + r"""{%- endif -%}
{{- '<|im_end|>\n' -}}
{%- endif -%}
{%- for message in messages -%}
{%- if loop.first and first_system -%}
{%- elif message.role == 'tool' -%}
{{- '<|im_start|>user\n<tool_response>\n' -}}{{- render(message.content) -}}{{- '\n</tool_response><|im_end|>\n' -}}
{%- elif message.role == 'assistant' -%}
{{- '<|im_start|>assistant\n' -}}{{- render(message.content) -}}
{%- for call in message.tool_calls or [] -%}
{%- set fn = call.function if call.function is defined else call -%}
{%- if not loop.first or message.content -%}{{- '\n' -}}{%- endif -%}
{{- '<tool_call>\n{"name": "' -}}{{- fn.name -}}{{- '", "arguments": ' -}}
{{- fn.arguments if fn.arguments is string else fn.arguments | tojson -}}{{- '}\n</tool_call>' -}}
{%- endfor -%}
{{- '<|im_end|>\n' -}}
{%- else -%}
{{- '<|im_start|>' + message.role + '\n' -}}{{- render(message.content) -}}{{- '<|im_end|>\n' -}}
{%- endif -%}
{%- endfor -%}
{%- if add_generation_prompt -%}
{{- '<|im_start|>assistant\n' -}}"""
        + think
        + "\n{%- endif -%}"
    )


#: The ``chatml`` variant (the tiny Qwen2.5-VL / Qwen3-VL models' template).
CHAT_TEMPLATE = chat_template("chatml")


def template_variant(processor: Any) -> str | None:
    """Which waa variant ``processor``'s chat template is, or ``None`` when it is another template."""
    current = getattr(processor, "chat_template", None)
    return next((v for v in VARIANTS if current == chat_template(v)), None)
