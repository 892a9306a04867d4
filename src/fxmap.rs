//! A small, fast, deterministic hash map for integer keys (vertex cells, edges), where the
//! standard SipHash dominated the cost of welding and edge counting on million-triangle
//! meshes. Not collision resistant: only for keys that come from geometry, never as a
//! defence against chosen input (a pathological mesh can only make it slower).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// A `HashMap` hashed with [`FxHasher`].
pub type FxHashMap<K, V> = HashMap<K, V, BuildHasherDefault<FxHasher>>;

/// An empty [`FxHashMap`] with room for `n` entries.
pub fn with_capacity<K, V>(n: usize) -> FxHashMap<K, V> {
    HashMap::with_capacity_and_hasher(n, BuildHasherDefault::default())
}

/// The multiply–rotate hash of rustc (word at a time): `h ← (rotl(h, 5) ⊕ w) · K`.
#[derive(Clone, Copy, Debug, Default)]
pub struct FxHasher {
    hash: u64,
}

const K: u64 = 0x51_7c_c1_b7_27_22_0a_95;

impl FxHasher {
    #[inline]
    fn add(&mut self, w: u64) {
        self.hash = (self.hash.rotate_left(5) ^ w).wrapping_mul(K);
    }
}

impl Hasher for FxHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        let mut chunks = bytes.chunks_exact(8);
        for c in &mut chunks {
            let mut w = [0u8; 8];
            w.copy_from_slice(c);
            self.add(u64::from_le_bytes(w));
        }
        let rest = chunks.remainder();
        if !rest.is_empty() {
            let mut w = [0u8; 8];
            w[..rest.len()].copy_from_slice(rest);
            self.add(u64::from_le_bytes(w));
        }
    }

    #[inline]
    fn write_u8(&mut self, i: u8) {
        self.add(i as u64);
    }

    #[inline]
    fn write_u32(&mut self, i: u32) {
        self.add(i as u64);
    }

    #[inline]
    fn write_u64(&mut self, i: u64) {
        self.add(i);
    }

    #[inline]
    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }

    #[inline]
    fn finish(&self) -> u64 {
        self.hash
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_kept_apart_and_found() {
        let mut m: FxHashMap<[i64; 3], u32> = with_capacity(0);
        let mut n = 0;
        for x in -20i64..20 {
            for y in -20i64..20 {
                for z in [-1i64, 0, 1, i64::MAX, i64::MIN] {
                    m.insert([x, y, z], n);
                    n += 1;
                }
            }
        }
        assert_eq!(m.len(), n as usize);
        assert_eq!(m.get(&[3, -4, 0]), Some(&(((3 + 20) * 40 + 16) * 5 + 1)));
        assert_eq!(m.get(&[3, -4, 2]), None);
        let mut e: FxHashMap<(u32, u32), u32> = with_capacity(4);
        e.insert((1, 2), 7);
        e.insert((2, 1), 8);
        assert_eq!((e[&(1, 2)], e[&(2, 1)]), (7, 8));
    }
}
