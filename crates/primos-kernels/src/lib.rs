//! The dense kernels under primos's math, each written once, over column-major slices: sums and
//! dot products ([`reduce`]), products of matrices and vectors ([`products`]) and solves with a
//! Cholesky factor ([`solve`]).
//!
//! # The summation order (primos's own)
//!
//! Every result is a fixed sequence of IEEE-754 additions, multiplications and divisions — no
//! fused multiply-add, no order that depends on the CPU, the thread count or the target — so
//! a kernel gives the same bits natively (with or without AVX) and in wasm:
//!
//! - **A reduction** (a sum Σ f(xᵢ), a dot product Σ xᵢyᵢ) over n terms keeps [`LANES`] = 8
//!   partial sums, starting at 0: term i of the first n − n mod 8 goes to partial sum i mod 8,
//!   in increasing i. The partial sums are combined as
//!   `((s₀ + s₄) + (s₂ + s₆)) + ((s₁ + s₅) + (s₃ + s₇))`, then the last n mod 8 terms are added
//!   in increasing i. (Eight chains of additions run side by side instead of one, and the
//!   compiler keeps them in vector registers.)
//! - **A product** `A·x` or `A·B` sums over the inner index k in increasing order, every output
//!   entry `((0 + a₀b₀) + a₁b₁) + …`; `Aᵀ·B` is a dot product (the reduction above) of a column
//!   of A with a column of B for every entry.
//! - **A Cholesky solve** L·Lᵀ·x = b runs L·y = b forward (yᵢ = bᵢ/Lᵢᵢ, then bⱼ −= yᵢ·Lⱼᵢ
//!   below it, j increasing) and Lᵀ·x = y backward (xᵢ = (yᵢ − L[i+1.., i]·x[i+1..])/Lᵢᵢ, the
//!   dot product a reduction).
//!
//! Maxima ([`reduce::max_abs`]) are exact in any order.
//!
//! # Dispatch
//!
//! The kernels are plain loops the compiler vectorises. The ones that carry a command's time
//! (the products and the solves, over whole matrices) are compiled twice by the `multiversion`
//! crate, for the baseline and with AVX, and the AVX copy is taken at run time where the CPU
//! has it: the same operations in the same order, four values to a register instead of two.

#![forbid(unsafe_code)]

pub mod products;
pub mod reduce;
pub mod solve;

/// How many partial sums a reduction keeps (see the crate's summation order).
pub const LANES: usize = 8;

pub use products::{gemv, matmul, tr_mul};
pub use reduce::{dot, max_abs, sum, sum_of, sum_of_pairs};
pub use solve::cholesky_solve;
