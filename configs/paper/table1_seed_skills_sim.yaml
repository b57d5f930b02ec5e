# Table 1, WAA + seed skills, simulator point cloud
#
# LIBERO-Pro, 360 episodes; the text-only seed library, consulted through the Skill Agent.
# Run it with your own endpoints (flags override the file), e.g.
#   waa eval --config configs/paper/table1_seed_skills_sim.yaml --dry-run            # the paper's episodes
#   waa eval --config configs/paper/table1_seed_skills_sim.yaml --workers 4          # run them (resumable)
# The paper's backbone is Gemini 3.7 Flash through Gemini's OpenAI-compatible endpoint; point
# --model / --base-url / --api-key-env (and the --<role>-... flags) at yours.

suites:                      # six LIBERO-Pro splits: Object, Goal, Spatial x position swap, task perturbation
  - libero_pro/object_swap
  - libero_pro/object_task
  - libero_pro/goal_swap
  - libero_pro/goal_task
  - libero_pro/spatial_swap
  - libero_pro/spatial_task
episodes_per_task: 6         # 60 episodes per ten-task split
seed: 0                      # the per-task init draw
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
    path: seed             # the text-only seed skills (the shipped `seed` library)
    mode: agent            # consulted through the Skill Agent
