# Table 1, WAA + evolved skills, fused RGB-D point cloud
#
# LIBERO-Pro, 360 episodes; as table1_evolved_skills_sim but the point cloud is fused from the
# rig's RGB-D views. (The VGGT row needs learned-reconstruction weights, which this project cannot ship.)
# Run it with your own endpoints (flags override the file), e.g.
#   waa eval --config configs/paper/table1_evolved_skills_rgbd.yaml --dry-run            # the paper's episodes
#   waa eval --config configs/paper/table1_evolved_skills_rgbd.yaml --workers 4          # run them (resumable)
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
    source: rgbd                # the scene point cloud: simulator, or fused RGB-D views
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
