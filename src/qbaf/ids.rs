//! The id index of a [`Qbaf`](super::Qbaf): each argument's position, found by its id's text.
//!
//! An open-addressing table with linear probing, at most three quarters full. A slot holds the
//! id's first 8 bytes and length beside its position, so a lookup of a short id reads one slot
//! and nothing else, and a longer id is read only when its first 8 bytes match. At 10^6
//! arguments the table is 32 MB and every lookup a cache miss: a caller looking up many ids can
//! [`IdIndex::prefetch`] the next ones while it works on this one, which hashbrown's tables (a
//! control group, then a slot) cannot offer.

use std::hash::BuildHasher;

use foldhash::fast::RandomState;

use super::graph::ArgumentId;

/// A slot: `[head, len << 32 | position]`, all zero when empty (an id is never empty). Plain
/// words, so a new table is zeroed memory the system hands out untouched: room a large body's
/// estimate leaves unused costs address space, not memory.
type Slot = [u64; 2];

#[derive(Clone, Default)]
pub(super) struct IdIndex {
    /// A power of two many slots, or none.
    slots: Vec<Slot>,
    /// How many slots hold an id.
    len: usize,
    /// Randomly seeded: ids come from untrusted bodies, and a fixed hash would let a client
    /// choose colliding ones.
    hasher: RandomState,
}

/// The sizes only: a QBAF of 10^6 arguments has 2^21 slots.
impl std::fmt::Debug for IdIndex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("IdIndex")
            .field("len", &self.len)
            .field("slots", &self.slots.len())
            .finish()
    }
}

/// The first 8 bytes of an id, zero-padded (an id holds no zero byte).
fn head(id: &[u8]) -> u64 {
    let mut bytes = [0u8; 8];
    let n = id.len().min(8);
    bytes[..n].copy_from_slice(&id[..n]);
    u64::from_le_bytes(bytes)
}

fn slot_len(slot: &Slot) -> usize {
    (slot[1] >> 32) as usize
}

fn slot_position(slot: &Slot) -> usize {
    (slot[1] & u64::from(u32::MAX)) as usize
}

/// Slots for `n` ids: at most three quarters full, so a lookup probes one or two cache lines.
fn slots_for(n: usize) -> usize {
    (n.saturating_mul(4) / 3 + 1).next_power_of_two().max(8)
}

/// `n` empty slots, zeroed memory on huge pages: lookups at random in a table of many 4 KB pages
/// are TLB misses.
fn slots(n: usize) -> Vec<Slot> {
    let v = vec![[0; 2]; n];
    super::pages::advise(&v);
    v
}

#[cfg(target_arch = "x86_64")]
fn prefetch(slot: &Slot) {
    use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
    // SAFETY: a prefetch is only a hint; it reads nothing and the address is a valid slot.
    unsafe { _mm_prefetch::<_MM_HINT_T0>((slot as *const Slot).cast::<i8>()) }
}

#[cfg(not(target_arch = "x86_64"))]
fn prefetch(_slot: &Slot) {}

impl IdIndex {
    /// An index with room for `n` ids before it grows.
    pub(super) fn with_capacity(n: usize) -> Self {
        IdIndex {
            slots: if n == 0 {
                Vec::new()
            } else {
                slots(slots_for(n))
            },
            len: 0,
            hasher: RandomState::default(),
        }
    }

    fn hash(&self, id: &[u8]) -> u64 {
        self.hasher.hash_one(id)
    }

    /// Where `hash` starts probing; the table is not empty.
    fn home(&self, hash: u64) -> usize {
        hash as usize & (self.slots.len() - 1)
    }

    /// Whether `slot` holds `id` (whose head is `head`); `ids` are the QBAF's, by position.
    fn holds(slot: &Slot, id: &[u8], head: u64, ids: &[ArgumentId]) -> bool {
        slot[0] == head
            && slot_len(slot) == id.len()
            && (id.len() <= 8 || ids[slot_position(slot)].as_str().as_bytes()[8..] == id[8..])
    }

    /// The position of `id`; `ids` are the QBAF's, by position.
    pub(super) fn find(&self, id: &str, ids: &[ArgumentId]) -> Option<usize> {
        if self.slots.is_empty() {
            return None;
        }
        let id = id.as_bytes();
        let head = head(id);
        let mask = self.slots.len() - 1;
        let mut i = self.home(self.hash(id));
        // Ends: at least a quarter of the slots are empty.
        loop {
            let slot = &self.slots[i];
            if slot_len(slot) == 0 {
                return None;
            }
            if Self::holds(slot, id, head, ids) {
                return Some(slot_position(slot));
            }
            i = (i + 1) & mask;
        }
    }

    /// Asks the processor to fetch the slot where a lookup of `id` starts: a caller with many
    /// ids to look up hints a few ahead, so their cache misses overlap.
    pub(super) fn prefetch(&self, id: &str) {
        if !self.slots.is_empty() {
            prefetch(&self.slots[self.home(self.hash(id.as_bytes()))]);
        }
    }

    /// Adds `id` at `position` (below 2^32), unless the index holds it: then `Err` with the
    /// position it has. `ids` are the QBAF's, by position, without `id`.
    pub(super) fn insert(
        &mut self,
        id: &str,
        position: u32,
        ids: &[ArgumentId],
    ) -> Result<(), usize> {
        if (self.len + 1) * 4 > self.slots.len() * 3 {
            self.grow(ids);
        }
        let id = id.as_bytes();
        let head = head(id);
        let mask = self.slots.len() - 1;
        let mut i = self.home(self.hash(id));
        loop {
            let slot = &mut self.slots[i];
            if slot_len(slot) == 0 {
                // Ids are at most 64 bytes.
                *slot = [head, (id.len() as u64) << 32 | u64::from(position)];
                self.len += 1;
                return Ok(());
            }
            if Self::holds(slot, id, head, ids) {
                return Err(slot_position(slot));
            }
            i = (i + 1) & mask;
        }
    }

    /// Twice the slots (at least enough for one more id), every id placed again.
    fn grow(&mut self, ids: &[ArgumentId]) {
        let n = slots_for(self.len + 1).max(self.slots.len() * 2);
        let old = std::mem::replace(&mut self.slots, slots(n));
        let mask = n - 1;
        for slot in old.iter().filter(|s| slot_len(s) != 0) {
            let len = slot_len(slot);
            // A short id is its head: the hash again without reading the id.
            let hash = if len <= 8 {
                self.hash(&slot[0].to_le_bytes()[..len])
            } else {
                self.hash(ids[slot_position(slot)].as_str().as_bytes())
            };
            let mut i = self.home(hash);
            while slot_len(&self.slots[i]) != 0 {
                i = (i + 1) & mask;
            }
            self.slots[i] = *slot;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ids(names: &[String]) -> Vec<ArgumentId> {
        names
            .iter()
            .map(|n| ArgumentId::parse(n).expect("valid id"))
            .collect()
    }

    #[test]
    fn finds_every_id_and_refuses_a_second_copy_through_growth() {
        // Short, exactly 8 bytes, and long ids sharing their first 8 bytes, from an empty
        // table (it grows many times) and from a presized one.
        let names: Vec<String> = (0..5000)
            .map(|i| match i % 3 {
                0 => format!("a{i}"),
                1 => format!("{:08}", i),
                _ => format!("prefix00-{i}"),
            })
            .collect();
        for mut index in [IdIndex::default(), IdIndex::with_capacity(names.len())] {
            let mut added = Vec::new();
            for (p, name) in names.iter().enumerate() {
                assert_eq!(index.insert(name, p as u32, &added), Ok(()), "{name}");
                added.push(ArgumentId::parse(name).expect("valid id"));
            }
            let all = ids(&names);
            for (p, name) in names.iter().enumerate() {
                assert_eq!(index.find(name, &all), Some(p), "{name}");
                assert_eq!(index.insert(name, 9999, &all), Err(p), "{name}");
            }
            // Neither a prefix, an extension nor a near miss of an id is found.
            for absent in [
                "a",
                "a1x",
                "0000000",
                "000000001",
                "prefix00-",
                "prefix00-5000",
            ] {
                assert_eq!(index.find(absent, &all), None, "{absent}");
            }
            assert_eq!(index.len, names.len());
            assert!(index.len * 4 <= index.slots.len() * 3);
        }
    }

    #[test]
    fn an_empty_index_finds_nothing() {
        let index = IdIndex::default();
        assert_eq!(index.find("a", &[]), None);
        index.prefetch("a");
        assert_eq!(IdIndex::with_capacity(0).find("a", &[]), None);
    }
}
