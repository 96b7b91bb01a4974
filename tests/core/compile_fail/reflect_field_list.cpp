// Must not compile: the field list of a reflected struct leaves out one of its fields, which
// would otherwise drop out of printing, parsing, overrides and the stage cache keys silently.
// With LIST_EVERY_FIELD defined (the control), the list names all three and it compiles.
#include <armxfer/core/reflect.hpp>

namespace missing {
struct Params {
  double eps = 0.05;
  int horizon = 200;
  bool verbose = false;
};
}  // namespace missing

#ifdef LIST_EVERY_FIELD
BOOST_HANA_ADAPT_STRUCT(missing::Params, eps, horizon, verbose);
#else
BOOST_HANA_ADAPT_STRUCT(missing::Params, eps, verbose);
#endif

int main() { return static_cast<int>(armxfer::to_text(missing::Params{}).size()); }
