"""The chat template of the tiny models: Qwen's ChatML with tools, images and ``<tool_call>`` blocks.

Real Qwen-VL checkpoints bring their own template; this one (our wording, Qwen's markup) gives
the tiny random-weight models the same token structure: tools listed as JSON lines inside
``<tools>``, one ``<|vision_start|><|image_pad|><|vision_end|>`` per image part, calls as
``<tool_call>{json}</tool_call>`` and, when ``enable_thinking`` is false, an empty think block
opening the assistant turn (as Qwen3 does).
"""

CHAT_TEMPLATE = r"""{%- macro render(content) -%}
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
<|im_start|>system
{% if first_system %}{{ render(messages[0].content) }}{% endif %}
{%- if tools %}

# Functions

Answer with exactly one function call when an action is needed. The functions are listed below,
one JSON signature per line, between <tools> and </tools>:
<tools>
{%- for tool in tools %}
{{ (tool.function if tool.function is defined else tool) | tojson }}
{%- endfor %}
</tools>

Write each call as a JSON object with "name" and "arguments" between <tool_call> and </tool_call>:
<tool_call>
{"name": <function name>, "arguments": <arguments object>}
</tool_call>
{%- endif %}<|im_end|>
{% endif -%}
{%- for message in messages -%}
{%- if loop.first and first_system -%}
{%- elif message.role == 'tool' -%}
<|im_start|>user
<tool_response>
{{ render(message.content) }}
</tool_response><|im_end|>
{% elif message.role == 'assistant' -%}
<|im_start|>assistant
{{ render(message.content) }}
{%- for call in message.tool_calls or [] -%}
{%- set fn = call.function if call.function is defined else call -%}
{%- if not loop.first or message.content %}
{% endif -%}
<tool_call>
{"name": "{{ fn.name }}", "arguments": {{ fn.arguments if fn.arguments is string else fn.arguments | tojson }}}
</tool_call>
{%- endfor %}<|im_end|>
{% else -%}
<|im_start|>{{ message.role }}
{{ render(message.content) }}<|im_end|>
{% endif -%}
{%- endfor -%}
{%- if add_generation_prompt -%}
<|im_start|>assistant
{% if enable_thinking is defined and enable_thinking is false %}<think>

</think>

{% endif -%}
{%- endif -%}"""
