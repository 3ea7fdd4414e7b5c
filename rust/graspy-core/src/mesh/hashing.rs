//! A fast hash for integer keys graspy builds itself (packed grid cells, float bit patterns).
//!
//! The keys are not attacker-chosen in a way that matters (a hostile file can at worst slow one
//! load down), so std's SipHash, built to resist hash flooding, buys nothing here and would
//! cost most of a weld.

use std::hash::Hasher;

#[derive(Default)]
pub struct CellHasher(u64);

const MULTIPLIER: u64 = 0x9e37_79b9_7f4a_7c15;

impl CellHasher {
    fn mix(&mut self, key: u64) {
        self.0 = (self.0.rotate_left(26) ^ key ^ (key >> 29)).wrapping_mul(MULTIPLIER);
    }
}

impl Hasher for CellHasher {
    fn finish(&self) -> u64 {
        self.0 ^ (self.0 >> 32)
    }
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.mix(u64::from_le_bytes(word));
        }
    }
    fn write_u64(&mut self, key: u64) {
        self.mix(key);
    }
    fn write_u128(&mut self, key: u128) {
        self.mix(key as u64);
        self.mix((key >> 64) as u64);
    }
}
