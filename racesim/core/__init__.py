"""The core every other layer builds on: errors, declared parameters, variables, the component
base class and its registry, smooth functions, compiled code and the interrupt guard.

Core modules import only the core, third-party libraries and :mod:`racesim.io.atomic` (see
``docs/architecture.md``; ``tests/foundation/test_architecture.py`` enforces it).
"""
