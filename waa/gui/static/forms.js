// Tool forms generated from the tool definitions (the JSON schema the agent is sent).
"use strict";

function fieldInput(name, schema, required, example) {
  const wrap = document.createElement("div");
  wrap.className = "field";
  const label = document.createElement("label");
  label.textContent = name + (required ? "" : " (optional)") + " ";
  wrap.appendChild(label);
  let get;
  const t = Array.isArray(schema.type) ? schema.type.find((x) => x !== "null") : schema.type;
  if (schema.enum) {
    const sel = document.createElement("select");
    if (!required) sel.appendChild(new Option("—", ""));
    for (const v of schema.enum) if (v !== null) sel.appendChild(new Option(v, v));
    label.appendChild(sel);
    get = () => (sel.value === "" ? undefined : sel.value);
  } else if (t === "boolean") {
    const cb = document.createElement("input");
    cb.type = "checkbox";
    if (example === true) cb.checked = true;
    label.appendChild(cb);
    get = () => cb.checked;
  } else if (t === "array") {
    const n = schema.minItems || schema.maxItems || 2;
    const items = schema.items || {};
    const boxes = [];
    for (let i = 0; i < n; i++) {
      const inp = document.createElement("input");
      inp.type = "number";
      inp.step = "any";
      inp.style.width = "70px";
      const lo = items.minimum ?? schema.minimum, hi = items.maximum ?? schema.maximum;
      if (lo !== undefined) inp.min = lo;
      if (hi !== undefined) inp.max = hi;
      if (required && Array.isArray(example)) inp.value = example[i];
      boxes.push(inp);
      label.appendChild(inp);
    }
    get = () => (boxes.every((b) => b.value === "") ? undefined : boxes.map((b) => Number(b.value)));
  } else if (t === "number" || t === "integer") {
    const inp = document.createElement("input");
    inp.type = "number";
    inp.step = t === "integer" ? "1" : "any";
    if (schema.minimum !== undefined) inp.min = schema.minimum;
    if (schema.maximum !== undefined) inp.max = schema.maximum;
    if (example !== undefined) inp.value = example;
    label.appendChild(inp);
    get = () => (inp.value === "" ? undefined : Number(inp.value));
  } else {
    const inp = document.createElement("input");
    inp.size = 30;
    inp.dataset.arg = name;
    if (schema.maxLength) inp.maxLength = schema.maxLength;
    label.appendChild(inp);
    get = () => (inp.value === "" ? undefined : inp.value);
  }
  const lo = schema.minimum ?? (schema.items || {}).minimum, hi = schema.maximum ?? (schema.items || {}).maximum;
  const text = schema.description || "";
  const range = /range/.test(text) || (lo === undefined && hi === undefined) ? "" : ` [${lo ?? "−∞"}, ${hi ?? "∞"}]`;
  const desc = document.createElement("div");
  desc.className = "desc";
  desc.textContent = text + range;
  wrap.appendChild(desc);
  return { wrap, get };
}

// One <details> per tool: its class, description, one input per argument, and a send button.
function buildToolForms(container, tools, send) {
  container.innerHTML = "";
  for (const tool of tools) {
    const d = document.createElement("details");
    d.className = "tool";
    d.dataset.tool = tool.name;
    const s = document.createElement("summary");
    s.innerHTML = `<b>${tool.name}</b><span class="cls ${tool.class}">${tool.class}</span>`;
    d.appendChild(s);
    const p = document.createElement("div");
    p.className = "desc dim";
    p.textContent = tool.description;
    d.appendChild(p);
    const params = tool.parameters || {};
    const req = new Set(params.required || []);
    const getters = {};
    for (const [name, schema] of Object.entries(params.properties || {})) {
      const f = fieldInput(name, schema, req.has(name), (tool.example || {})[name]);
      getters[name] = f.get;
      d.appendChild(f.wrap);
    }
    const b = document.createElement("button");
    b.textContent = "send " + tool.name;
    b.className = "send-tool";
    b.onclick = () => {
      const args = {};
      for (const [k, g] of Object.entries(getters)) {
        const v = g();
        if (v !== undefined) args[k] = v;
      }
      send(tool.name, args);
    };
    d.appendChild(b);
    container.appendChild(d);
  }
}
