name: expert
version: "1"
description: >-
  The fuller hand-written library (text and key-state cards, no reference images): the seed skills with
  the lessons that make them reliable for a model pilot, including a stove-knob skill whose success check
  is the burner, not the knob. Not the paper's seed condition (that is `seed`).
