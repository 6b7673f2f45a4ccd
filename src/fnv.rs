//! The 64-bit FNV-1a hash: enough to notice any changed byte, no crypto crate needed.
//! It digests a sweep's plan in its shard files ([`crate::study::shard`]) and the
//! golden snapshot fields in the tests.
//!
//! $h_0 = \mathtt{cbf29ce484222325}$, then for each byte $b$:
//! $h \leftarrow (h \oplus b) \times \mathtt{100000001b3} \bmod 2^{64}$.
//!
//! ```
//! assert_eq!(sph1d::fnv::fnv1a(b""), 0xcbf2_9ce4_8422_2325);
//! assert_eq!(sph1d::fnv::fnv1a(b"foobar"), 0x8594_4171_f739_67e8);
//! ```

/// The 64-bit FNV-1a hash of `bytes`.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |hash, &b| {
        (hash ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}
