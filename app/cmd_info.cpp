#include <fstream>
#include "atomic_file.h"
#include <iostream>

#include "commands.h"
#include "effect.h"
#include "effects.h"
#include "schema.h"

namespace dibble::app {

int cmd_models() {
  std::cout << "Effects (choose per material pair in [[pairs]]: normal, tangential, rolling, extras):\n";
  for (const auto* e : models::Registry::instance().all()) {
    std::cout << "\n" << models::role_name(e->role) << " = \"" << e->name << "\"   " << e->summary << "\n"
              << "    source: " << e->source << (e->role == models::Role::Bond ? "\n    state per bond: " + std::to_string(e->history_slots) + " doubles\n"
                                                  : "\n    history slots per contact: " + std::to_string(e->history_slots) + "\n");
    for (const auto& p : e->params)
      std::cout << "    " << p.name << " [" << p.unit << "] default " << p.def << ", range [" << p.min << ", "
                << p.max << "]: " << p.doc << "\n";
  }
  std::cout << "\nMechanism effects (switch on in [mechanism] effects = [...]):\n";
  for (const auto& e : mechanism::mechanism_effects())
    std::cout << "\n\"" << e.name << "\"   " << e.summary << "\n    " << e.param << " [" << e.unit << "] default 0, range ["
              << e.min << ", " << e.max << "]\n";
  return 0;
}

int cmd_docs(const std::string& path) {
  if (path.empty() || path == "-") {
    std::cout << schema_markdown();
    return 0;
  }
  write_file_atomically(path, schema_markdown());
  std::cout << "wrote " << path << "\n";
  return 0;
}

}  // namespace dibble::app
