#include "cli.hpp"
int armxfer::cli::run_arm7(const std::string& cmd, const Args& a) { return run_for_arm<7>(cmd, a); }
