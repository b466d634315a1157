//! C ABI library librps3 for PLC and legacy C code
