//! Serialized FMU states forged for the refusal tests: the layout of `Instance::serialize`,
//! with a checksum computed here, not by the code under test.

/// FNV-1a 128 over `bytes`: the published offset basis and prime (draft-eastlake-fnv), typed
/// here so that a forged state's checksum does not come from the code under test.
pub fn fnv1a_128(bytes: &[u8]) -> u128 {
    let mut h: u128 = 144_066_263_297_769_815_596_495_629_667_062_367_629;
    let prime: u128 = (1 << 88) + (1 << 8) + 0x3b;
    for &b in bytes {
        h ^= u128::from(b);
        h = h.wrapping_mul(prime);
    }
    h
}

/// `state` (a genuine serialized state) with its numbers changed by `change`, count and checksum
/// made right again. The layout of `Instance::serialize`: magic 8 bytes, model hash 16, version
/// 4, count 4, the numbers as little-endian f64, FNV-1a 128 of everything before it. The
/// numbers: [mode, time, start, stop, n, the n values, the n derivatives, the model's count,
/// the model's numbers].
pub fn forge(state: &[u8], change: impl FnOnce(&mut Vec<f64>)) -> Vec<u8> {
    let mut nums: Vec<f64> = state[32..state.len() - 16]
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    change(&mut nums);
    let mut b = state[..28].to_vec();
    b.extend((nums.len() as u32).to_le_bytes());
    for x in nums {
        b.extend(x.to_le_bytes());
    }
    let sum = fnv1a_128(&b);
    b.extend(sum.to_le_bytes());
    b
}

/// The index in a state's numbers of the derivative of variable `vr` (after the five header
/// numbers and the n values).
pub fn derivative_slot(state: &[u8], vr: u32) -> usize {
    let n = f64::from_le_bytes(state[32 + 8 * 4..32 + 8 * 5].try_into().unwrap());
    5 + n as usize + vr as usize
}
