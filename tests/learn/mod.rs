//! Integration tests of the learning core (`mujoban-learn`): tiny-budget training runs that
//! prove the learners learn, and bit-exact resume.

mod learning;
