//! walkgen
