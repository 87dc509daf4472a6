#include "apps/commands.h"

namespace navfuse::apps {

void AddCompareCommand(CLI::App& app) {
  AddNotBuiltCommand(app, "compare", "smoother vs filter vs VN-100 vs GPS");
}

}  // namespace navfuse::apps
