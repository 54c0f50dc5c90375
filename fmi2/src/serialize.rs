//! Self-contained, versioned serialization of an FMU state: no pointers, so a state saved in one
//! process restores in another.
//!
//! Layout (little endian): magic `b"FMI2STA\0"`, format version u32, FNV-1a hash of the GUID u64,
//! payload length u32 (count of f64), payload, FNV-1a checksum u64 of everything before it.
//! The payload is `[state, time, stop_time_defined, stop_time, last_successful_time, model...]`.

use super::FmuModel;
use super::fnv1a;
use super::instance::{Snapshot, State};

const MAGIC: &[u8; 8] = b"FMI2STA\0";
const VERSION: u32 = 2;
const SEED: u64 = 0xcbf2_9ce4_8422_2325;

fn state_code(s: State) -> f64 {
    s as u32 as f64
}

fn state_from(code: f64) -> Option<State> {
    [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepFailed,
        State::Terminated,
        State::Error,
    ]
    .into_iter()
    .find(|s| state_code(*s) == code)
}

pub fn encode<M: FmuModel>(guid: &str, s: &Snapshot<M>) -> Vec<u8> {
    let mut payload = vec![
        state_code(s.state),
        s.time,
        s.stop_time.is_some() as u8 as f64,
        s.stop_time.unwrap_or(0.0),
        s.last_successful_time,
    ];
    s.model.save(&mut payload);
    let mut out = Vec::with_capacity(32 + 8 * payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&fnv1a(guid.as_bytes(), SEED).to_le_bytes());
    out.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    for v in &payload {
        out.extend_from_slice(&v.to_le_bytes());
    }
    let sum = fnv1a(&out, SEED);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

pub fn decode<M: FmuModel>(guid: &str, bytes: &[u8], model: &mut M) -> Result<Snapshot<M>, String> {
    let header = 8 + 4 + 8 + 4;
    if bytes.len() < header + 8 {
        return Err(format!(
            "serialized state too short ({} bytes)",
            bytes.len()
        ));
    }
    if &bytes[..8] != MAGIC {
        return Err("not a serialized FMU state of this layer (bad magic)".into());
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
    if version != VERSION {
        return Err(format!(
            "serialized state has format version {version}, this FMU reads {VERSION}"
        ));
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    if fnv1a(body, SEED) != u64::from_le_bytes(sum.try_into().unwrap()) {
        return Err("serialized state is corrupted (checksum mismatch)".into());
    }
    if u64::from_le_bytes(bytes[12..20].try_into().unwrap()) != fnv1a(guid.as_bytes(), SEED) {
        return Err("serialized state belongs to another model (GUID mismatch)".into());
    }
    let n = u32::from_le_bytes(bytes[20..24].try_into().unwrap()) as usize;
    if body.len() != header + 8 * n {
        return Err("serialized state length does not match its header".into());
    }
    let payload: Vec<f64> = body[header..]
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    if payload.len() < 5 {
        return Err("serialized state payload too short".into());
    }
    let state = state_from(payload[0]).ok_or("serialized state has an invalid instance state")?;
    let (time, stop_flag, stop, last) = (payload[1], payload[2], payload[3], payload[4]);
    if !(time.is_finite() && last.is_finite() && stop.is_finite())
        || !(stop_flag == 0.0 || stop_flag == 1.0)
        || (stop_flag == 1.0 && stop < time)
        || last > time
    {
        return Err("serialized state has an invalid clock (time, stop time)".into());
    }
    model.load(&payload[5..])?;
    Ok(Snapshot {
        model: model.clone(),
        state,
        time: payload[1],
        stop_time: (payload[2] != 0.0).then_some(payload[3]),
        last_successful_time: payload[4],
    })
}
