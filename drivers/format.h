// Printf: printf into a std::string of whatever length the values need (a fixed buffer would
// cut a huge value short and leave a different number in a sentence or a message).
#pragma once

#include <string>

namespace navfuse {

__attribute__((format(printf, 1, 2))) std::string Printf(const char* format, ...);

}  // namespace navfuse
