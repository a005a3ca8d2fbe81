#include "core/error.hpp"

namespace tubebed {

void throwInternal(const char* condition, const char* file, int line) {
    throw InternalError(std::string("internal check failed: ") + condition + " at " + file + ":" +
                        std::to_string(line));
}

} // namespace tubebed
