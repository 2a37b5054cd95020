// toml++'s implementation compiled here, with the harnesses' instrumentation: Debian ships toml++ as a
// shared library (TOML_HEADER_ONLY=0), which libFuzzer cannot see into. These definitions take precedence
// over the library's at link time, so the TOML parser's branches guide the case, study, goal and space
// harnesses too.
//
// Its internal assertions are off, as in the shipped library: toml++ 3.3.0 asserts a precondition of
// parse_key() that its table-header parser can break on malformed input ("[\nx]", "[[[1]]]": upstream
// marzer/tomlplusplus#301), where the release library reports an ordinary parse error. With them on, every
// harness would stop at that one dependency bug.
#define TOML_ASSERT(expr) static_assert(true)
#define TOML_IMPLEMENTATION
#include <toml++/toml.h>
