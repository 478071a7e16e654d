// Placeholder: the CLI (lang/cli/cli.cpp) replaces this.
#include <cstdio>
int main() { std::puts("strata " STRATA_VERSION); return 0; }
