// The one symbol a command module exports: its registry, filled by the FOG_COMMANDs of the
// cmd_*.cpp files linked into it when the module was loaded (modules.cpp calls it).
#include "command.hpp"

extern "C" __attribute__((visibility("default"))) std::vector<fog::app::CommandInfo>* fogscreen_module_commands() {
  return &fog::app::command_registry();
}
