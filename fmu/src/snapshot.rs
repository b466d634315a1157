//! FMU states for `fmi2GetFMUstate` / `fmi2SetFMUstate` and their byte serialization.
//!
//! A snapshot is the mode plus [`ModelData`]: values only, so a serialized state can be
//! restored into another instance of the same model (even in another process).
//!
//! Byte layout (little endian): magic `RPS3FMU` + format version 5 (8 bytes), kind (u8),
//! mode (u8), stop time defined (u8), interface (u8: 0 co-simulation, 1 Model Exchange),
//! number of values n (u32), then f64s:
//! time, start time, stop time, x[6], input derivatives[6], the last valid outputs
//! (`N_OUTPUT_SLOTS`: the evaluated `DesignOutput::to_array`, then the motion's 9 values),
//! values[n]; then the strings, each a u32 byte count and UTF-8 bytes: `motion_file`, and a
//! byte 1 followed by the path and the text of the motion file read at initialization (so the
//! state restores without the file), or a byte 0.

use crate::instance::{Fallible, Instance, ModelData, N_OUTPUT_SLOTS};
use crate::model::LoadedMotion;
use crate::state_machine::{Interface, Mode};
use crate::FmuKind;

pub const SNAPSHOT_MAGIC: u64 = 0x5250_5333_5354_4154; // "RPS3STAT"
const BYTES_MAGIC: [u8; 8] = *b"RPS3FMU\x05";
const HEADER: usize = 16;
const FIXED_F64: usize = 3 + 6 + 6 + N_OUTPUT_SLOTS;

#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    pub magic: u64,
    pub kind: FmuKind,
    pub interface: Interface,
    pub mode: Mode,
    pub data: ModelData,
}

impl Snapshot {
    pub fn of(inst: &Instance) -> Snapshot {
        Snapshot {
            magic: SNAPSHOT_MAGIC,
            kind: inst.kind,
            interface: inst.interface,
            mode: inst.mode,
            data: inst.data.clone(),
        }
    }

    pub fn restore_into(&self, inst: &mut Instance) -> Fallible<()> {
        if self.kind != inst.kind {
            return Err(format!(
                "fmi2SetFMUstate: the state belongs to {}, this instance is {}",
                self.kind.model_identifier(),
                inst.kind.model_identifier()
            ));
        }
        if self.interface != inst.interface {
            return Err(format!(
                "fmi2SetFMUstate: the state belongs to a {} instance, this instance is {}",
                self.interface.name(),
                inst.interface.name()
            ));
        }
        if self.data.values.len() != inst.table.len() {
            return Err(format!(
                "fmi2SetFMUstate: the state has {} values, expected {}",
                self.data.values.len(),
                inst.table.len()
            ));
        }
        inst.data = self.data.clone();
        inst.mode = self.mode;
        Ok(())
    }

    pub fn serialized_size(&self) -> usize {
        let strings = 4 + self.data.motion_file.len()
            + 1
            + self.data.motion.as_ref().map_or(0, |m| 8 + m.path.len() + m.text.len());
        HEADER + 8 * (FIXED_F64 + self.data.values.len()) + strings
    }

    pub fn to_bytes(&self) -> Vec<u8> {
        let d = &self.data;
        let mut b = Vec::with_capacity(self.serialized_size());
        b.extend_from_slice(&BYTES_MAGIC);
        b.push(match self.kind {
            FmuKind::Inverse => 0,
            FmuKind::Forward => 1,
        });
        b.push(self.mode as u8);
        b.push(d.stop_time.is_some() as u8);
        b.push(match self.interface {
            Interface::CoSimulation => 0,
            Interface::ModelExchange => 1,
        });
        b.extend_from_slice(&(d.values.len() as u32).to_le_bytes());
        let fixed = [d.time, d.start_time, d.stop_time.unwrap_or(0.0)];
        let derivs = d.input_derivs.as_flattened();
        let all = fixed
            .iter()
            .chain(&d.x)
            .chain(derivs)
            .chain(&d.last_outputs);
        for v in all.chain(&d.values) {
            b.extend_from_slice(&v.to_le_bytes());
        }
        string_into(&mut b, &d.motion_file);
        match &d.motion {
            None => b.push(0),
            Some(m) => {
                b.push(1);
                string_into(&mut b, &m.path);
                string_into(&mut b, &m.text);
            }
        }
        b
    }

    pub fn from_bytes(b: &[u8], expected_kind: FmuKind, expected_interface: Interface) -> Fallible<Snapshot> {
        const F: &str = "fmi2DeSerializeFMUstate";
        if b.len() < HEADER || b[..8] != BYTES_MAGIC {
            return Err(format!(
                "{F}: the {} bytes are not a serialized rps3-fmu state (format 5)",
                b.len()
            ));
        }
        let kind = match b[8] {
            0 => FmuKind::Inverse,
            1 => FmuKind::Forward,
            k => return Err(format!("{F}: unknown model kind {k}")),
        };
        if kind != expected_kind {
            return Err(format!(
                "{F}: the state belongs to {}, this instance is {}",
                kind.model_identifier(),
                expected_kind.model_identifier()
            ));
        }
        let mode =
            Mode::from_u8(b[9]).ok_or_else(|| format!("{F}: unknown instance state {}", b[9]))?;
        let interface = match b[11] {
            0 => Interface::CoSimulation,
            1 => Interface::ModelExchange,
            k => return Err(format!("{F}: unknown interface {k}")),
        };
        if interface != expected_interface {
            return Err(format!(
                "{F}: the state belongs to a {} instance, this instance is {}",
                interface.name(),
                expected_interface.name()
            ));
        }
        // A state of one interface in a mode of the other cannot be restored.
        let me_mode = matches!(mode, Mode::EventMode | Mode::ContinuousTimeMode);
        let cs_mode = matches!(mode, Mode::StepComplete | Mode::StepFailed | Mode::StepCanceled);
        if (interface == Interface::CoSimulation && me_mode) || (interface == Interface::ModelExchange && cs_mode) {
            return Err(format!("{F}: state {} is not a state of {}", mode.name(), interface.name()));
        }
        let n = u32::from_le_bytes([b[12], b[13], b[14], b[15]]) as usize;
        let size = HEADER + 8 * (FIXED_F64 + n);
        if b.len() < size {
            return Err(format!(
                "{F}: {} bytes given, the header announces at least {size}",
                b.len()
            ));
        }
        let mut rest = Reader { b: &b[size..], at: size };
        let motion_file = rest.string("motion_file")?;
        let motion = match rest.byte("the motion flag")? {
            0 => None,
            1 => {
                let path = rest.string("the motion file's path")?;
                let text = rest.string("the motion file's text")?;
                Some(LoadedMotion::from_text(path, text).map_err(|e| format!("{F}: the state's motion file: {e}"))?)
            }
            k => return Err(format!("{F}: motion flag {k}: expected 0 or 1")),
        };
        if !rest.b.is_empty() {
            return Err(format!("{F}: {} bytes follow the end of the state at byte {}", rest.b.len(), rest.at));
        }
        let f: Vec<f64> = b[HEADER..size]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
        // The times, the integrator state, the input derivatives and the last valid outputs
        // of a state this FMU serialized are finite (variable values may be NaN before they
        // are first computed); anything else is corrupt and would surface as NaN outputs later.
        let has_stop = b[10] != 0;
        if let Some(i) = (0..FIXED_F64).find(|&i| (i != 2 || has_stop) && !f[i].is_finite()) {
            return Err(format!(
                "{F}: value {i} of the serialized state is {}: expected a finite number",
                f[i]
            ));
        }
        let data = ModelData {
            time: f[0],
            start_time: f[1],
            stop_time: (b[10] != 0).then_some(f[2]),
            x: std::array::from_fn(|i| f[3 + i]),
            input_derivs: [
                std::array::from_fn(|i| f[9 + i]),
                std::array::from_fn(|i| f[12 + i]),
            ],
            last_outputs: std::array::from_fn(|i| f[15 + i]),
            values: f[FIXED_F64..].to_vec(),
            motion_file,
            motion,
        };
        Ok(Snapshot {
            magic: SNAPSHOT_MAGIC,
            kind,
            interface,
            mode,
            data,
        })
    }
}

fn string_into(b: &mut Vec<u8>, s: &str) {
    b.extend_from_slice(&(s.len() as u32).to_le_bytes());
    b.extend_from_slice(s.as_bytes());
}

/// The strings after the numbers of a serialized state.
struct Reader<'a> {
    b: &'a [u8],
    /// The offset of `b` in the whole state, for messages.
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize, what: &str) -> Fallible<&[u8]> {
        if self.b.len() < n {
            return Err(format!(
                "fmi2DeSerializeFMUstate: the state ends at byte {} inside {what} ({n} bytes announced, {} left)",
                self.at + self.b.len(),
                self.b.len()
            ));
        }
        let (head, tail) = self.b.split_at(n);
        self.b = tail;
        self.at += n;
        Ok(head)
    }

    fn byte(&mut self, what: &str) -> Fallible<u8> {
        Ok(self.take(1, what)?[0])
    }

    fn string(&mut self, what: &str) -> Fallible<String> {
        let len = self.take(4, what)?;
        let n = u32::from_le_bytes([len[0], len[1], len[2], len[3]]) as usize;
        let bytes = self.take(n, what)?;
        String::from_utf8(bytes.to_vec()).map_err(|_| format!("fmi2DeSerializeFMUstate: {what} is not UTF-8"))
    }
}
