// Placeholder: binding of lang::Program to runtime::Scene lands here.
namespace strata::cli {}
