//! placeholder while odg-infer is written
