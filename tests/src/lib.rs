//! Whole-system tests live in `tests/`; `vm/` is the VM harness for the vcan route.
