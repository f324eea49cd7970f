"""Python bindings (ctypes) of the generated C: :mod:`hkd.model` (a robot's generated functions) and
:mod:`hkd.solver` (the HS-DDP runtime). The C ABI they use is read from ``generated/hkd_abi.json`` by
:mod:`hkd.abi`; the bindings need no compiler or CasADi (hkd.checks,
which compares them with the symbolic model, does)."""
