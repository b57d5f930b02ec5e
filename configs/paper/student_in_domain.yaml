# The student evaluation, in domain
#
# LIBERO-Pro, six splits x 10 tasks x 1 episode = 60 episodes at init states of the training
# run's draw (table1_evolved_skills_sim: the same seed; the first of each task's draw).
# Only the main agent is the fine-tuned student; Imagination, Skill Agent and grounding stay on the teacher.
# Run it with your own endpoints (flags override the file), e.g.
#   waa eval --config configs/paper/student_in_domain.yaml --dry-run            # the paper's episodes
#   waa eval --config configs/paper/student_in_domain.yaml --workers 4          # run them (resumable)
# The paper's backbone is Gemini 3.7 Flash through Gemini's OpenAI-compatible endpoint; point
# --model / --base-url / --api-key-env (and the --<role>-... flags) at yours.

suites:                      # six LIBERO-Pro splits: Object, Goal, Spatial x position swap, task perturbation
  - libero_pro/object_swap
  - libero_pro/object_task
  - libero_pro/goal_swap
  - libero_pro/goal_task
  - libero_pro/spatial_swap
  - libero_pro/spatial_task
episodes_per_task: 1         # 60 episodes
seed: 0                      # the per-task init draw
episode:
  pilot:
    type: openai
    options:
      answer_format: call    # the student learned call-only targets (waa sft export's default): prompt it so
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
    main:                    # the fine-tuned student replaces only the main agent (served e.g. by vLLM)
      model: waa-student
      base_url: http://127.0.0.1:8000/v1
    imagination:             # the teacher roles stay on the hosted model
      model: gemini-3.7-flash
      base_url: https://generativelanguage.googleapis.com/v1beta/openai/
      api_key_env: GEMINI_API_KEY
    skill:
      model: gemini-3.7-flash
      base_url: https://generativelanguage.googleapis.com/v1beta/openai/
      api_key_env: GEMINI_API_KEY
    grounding:
      model: gemini-3.7-flash
      base_url: https://generativelanguage.googleapis.com/v1beta/openai/
      api_key_env: GEMINI_API_KEY
  skills:
    path: runs/libraries/evolved   # learned from LIBERO-90 only, then frozen (see the README)
    mode: agent
