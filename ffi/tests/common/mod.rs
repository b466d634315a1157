pub mod header_gen;
