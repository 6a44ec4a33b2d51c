# planner/rl/: the learned planners (MoE-D3QN and the DQN family). agent.cpp is the only file
# that includes torch (each torch TU costs ~15 s to compile); torch headers are SYSTEM includes so
# -Wall -Wextra stays about our code.
add_library(hcpp_planner_rl STATIC
  agent.cpp
  beam_search.cpp
  compressed_bytes.cpp
  demonstrations.cpp
  hierarchical.cpp
  learned_planner.cpp
  model_file.cpp
  replay_buffer.cpp
  rl_settings.cpp
  rollout.cpp
  rollout_search.cpp
  trainer.cpp
)
target_include_directories(hcpp_planner_rl SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
target_link_libraries(hcpp_planner_rl PUBLIC hcpp_planner nlohmann_json::nlohmann_json
                      PRIVATE ${TORCH_LIBRARIES} ZLIB::ZLIB hcpp_warnings)
# Where shippedModelPath() finds the repository's shipped models (models/), unless
# $HCPP_MODELS_DIR says otherwise.
target_compile_definitions(hcpp_planner_rl PRIVATE HCPP_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
