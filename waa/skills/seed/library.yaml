name: seed
version: "1"
description: Text-only seed skills written from the harness tool API (no demonstrations, no reference images).
