name: seed
version: "1"
description: >-
  The paper's starting condition: text-only skills written from the harness tool API, without
  parameters, fixed sequences, reference images or a stove procedure; lessons evolution is shown to
  learn are absent. The fuller hand-written library ships as expert.
