# Table 3 (robosuite), WAA + the frozen skills learned from LIBERO-90
#
# Cube lift, stack and restack, with the LIBERO-evolved library (no robosuite rollout updates it).
# Run it with your own endpoints (flags override the file), e.g.
#   waa eval --config configs/paper/table3_robosuite_libero_skills.yaml --dry-run            # the paper's episodes
#   waa eval --config configs/paper/table3_robosuite_libero_skills.yaml --workers 4          # run them (resumable)
# The paper's backbone is Gemini 3.7 Flash through Gemini's OpenAI-compatible endpoint; point
# --model / --base-url / --api-key-env (and the --<role>-... flags) at yours.

suites:
  - robosuite                # cube lift, stack and restack
episodes_per_task: 10        # the paper gives rates only; 10 per task is consistent with every one of them
seed: 0
episode:
  pilot:
    type: openai
  harness:
    source: sim                # the scene point cloud: simulator, or fused RGB-D views
    grounding: vlm           # grounding by the model (the paper's; `sim` is privileged)
    control:                 # per episode: 50 main-agent turns, 50 physical operations, one hour
      max_turns: 50
      max_physical_ops: 50
      max_wall_s: 3600
      max_imagination_turns: 6
    workspace:
      panel_size: 1024       # the paper's Canvas resolution (--panel-size paper)
  models:
    main:                    # the main agent (with no role of its own, every other role uses this endpoint)
      model: gemini-3.7-flash
      base_url: https://generativelanguage.googleapis.com/v1beta/openai/
      api_key_env: GEMINI_API_KEY
  skills:
    path: runs/libraries/evolved   # learned from LIBERO-90 only, then frozen (see the README)
    mode: agent
