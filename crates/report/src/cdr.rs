//! The ROS 2 wire format of the messages in `log.mcap`: XCDR1 ("plain CDR"), little endian,
//! as rmw's Fast DDS and Cyclone DDS write it and every MCAP reader with ROS 2 support
//! decodes it (`message_encoding = "cdr"`).
//!
//! A message is the 4-byte encapsulation header `00 01 00 00` (CDR_LE) and then its fields
//! in declaration order. A primitive of n bytes starts at a multiple of n counted from the
//! first byte *after* the header (zero padding before it); a string is a `u32` length that
//! counts its terminating NUL, the UTF-8 bytes and the NUL; a sequence is a `u32` element
//! count and the elements (a fixed-size array has no count). Only what our messages use
//! is here.

/// Encapsulation kind CDR_LE (plain CDR, little endian) and two option bytes.
const HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// One message being serialised into a buffer kept from message to message, so encoding
/// allocates only while the buffer grows to the largest message.
#[derive(Debug, Default)]
pub struct Cdr {
    buf: Vec<u8>,
}

impl Cdr {
    pub fn new() -> Self {
        Self::default()
    }

    /// Starts a new message: the buffer holds the header alone.
    pub fn start(&mut self) -> &mut Self {
        self.buf.clear();
        self.buf.extend_from_slice(&HEADER);
        self
    }

    /// The message so far, header included.
    pub fn bytes(&self) -> &[u8] {
        &self.buf
    }

    /// Zero padding up to a multiple of `n` bytes past the header.
    fn align(&mut self, n: usize) {
        let offset = self.buf.len() - HEADER.len();
        let pad = (n - offset % n) % n;
        self.buf.resize(self.buf.len() + pad, 0);
    }

    pub fn u8(&mut self, v: u8) -> &mut Self {
        self.buf.push(v);
        self
    }

    pub fn bool(&mut self, v: bool) -> &mut Self {
        self.u8(u8::from(v))
    }

    pub fn i32(&mut self, v: i32) -> &mut Self {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
        self
    }

    pub fn u32(&mut self, v: u32) -> &mut Self {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
        self
    }

    pub fn f32(&mut self, v: f32) -> &mut Self {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
        self
    }

    pub fn f64(&mut self, v: f64) -> &mut Self {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
        self
    }

    /// Several `float64` fields in a row (a `Vector3`'s x, y, z, a fixed `float64[N]`).
    pub fn f64s(&mut self, v: &[f64]) -> &mut Self {
        for &x in v {
            self.f64(x);
        }
        self
    }

    /// `float64[]`: the count, then the elements (the first aligned to 8).
    pub fn f64_seq(&mut self, v: &[f64]) -> &mut Self {
        self.seq_len(v.len());
        self.f64s(v)
    }

    /// A sequence's element count; the caller then writes the elements.
    pub fn seq_len(&mut self, n: usize) -> &mut Self {
        self.u32(u32::try_from(n).expect("a sequence of fewer than 2^32 elements"))
    }

    /// `string`: length with the NUL, the bytes, the NUL.
    pub fn string(&mut self, s: &str) -> &mut Self {
        self.seq_len(s.len() + 1);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
        self
    }

    /// `string[]`.
    pub fn string_seq<S: AsRef<str>>(&mut self, v: &[S]) -> &mut Self {
        self.seq_len(v.len());
        for s in v {
            self.string(s.as_ref());
        }
        self
    }

    /// `builtin_interfaces/Time` (and `Duration`): `int32 sec`, `uint32 nanosec`, from a
    /// time in nanoseconds (≥ 0, below 2^31 s).
    pub fn time(&mut self, ns: u64) -> &mut Self {
        let sec = i32::try_from(ns / 1_000_000_000).unwrap_or(i32::MAX);
        self.i32(sec).u32((ns % 1_000_000_000) as u32)
    }

    /// `std_msgs/Header`: the stamp (ns) and the frame.
    pub fn header(&mut self, ns: u64, frame_id: &str) -> &mut Self {
        self.time(ns).string(frame_id)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hex(b: &[u8]) -> String {
        b.iter()
            .map(|x| format!("{x:02x}"))
            .collect::<Vec<_>>()
            .join(" ")
    }

    #[test]
    fn a_float64_message_is_the_header_and_eight_bytes() {
        // std_msgs/Float64 { data: 1.5 }: 1.5 = 0x3FF8000000000000, little endian.
        let mut c = Cdr::new();
        c.start().f64(1.5);
        assert_eq!(hex(c.bytes()), "00 01 00 00 00 00 00 00 00 00 f8 3f");
    }

    #[test]
    fn a_string_counts_its_nul_and_is_padded_before_what_follows() {
        // std_msgs/String { data: "ab" } then a float64: length 3, 'a' 'b' NUL (offset 7),
        // one pad byte to offset 8, then 2.0 = 0x4000000000000000.
        let mut c = Cdr::new();
        c.start().string("ab").f64(2.0);
        assert_eq!(
            hex(c.bytes()),
            "00 01 00 00 03 00 00 00 61 62 00 00 00 00 00 00 00 00 00 40"
        );
        // The empty string is length 1 and the NUL.
        c.start().string("");
        assert_eq!(hex(c.bytes()), "00 01 00 00 01 00 00 00 00");
    }

    #[test]
    fn alignment_counts_from_after_the_header() {
        // A byte, then a u32 (to offset 4), then a float64 (offset 8 already aligned), then
        // a byte and a float64 padded from offset 17 to 24.
        let mut c = Cdr::new();
        c.start()
            .u8(7)
            .u32(0x0102_0304)
            .f64(0.0)
            .bool(true)
            .f64(-0.0);
        assert_eq!(
            hex(c.bytes()),
            "00 01 00 00 07 00 00 00 04 03 02 01 00 00 00 00 00 00 00 00 \
             01 00 00 00 00 00 00 00 00 00 00 00 00 00 00 80"
        );
        assert_eq!(c.bytes().len(), 4 + 32);
    }

    #[test]
    fn a_header_and_sequences_as_joint_state_writes_them() {
        // sensor_msgs/JointState with stamp 1.000000002 s, frame "", one joint "j" at 0.5
        // rad and empty velocity and effort:
        //   sec 1 | nanosec 2 | frame len 1, NUL, pad 3 | names count 1 | "j": len 2, 'j',
        //   NUL, pad 2 | position count 1 (offset 28) | 0.5 at 32, aligned already |
        //   velocity count 0 | effort count 0
        let mut c = Cdr::new();
        c.start()
            .header(1_000_000_002, "")
            .string_seq(&["j"])
            .f64_seq(&[0.5])
            .f64_seq(&[])
            .f64_seq(&[]);
        assert_eq!(
            hex(c.bytes()),
            "00 01 00 00 01 00 00 00 02 00 00 00 01 00 00 00 00 00 00 00 \
             01 00 00 00 02 00 00 00 6a 00 00 00 01 00 00 00 \
             00 00 00 00 00 00 e0 3f 00 00 00 00 00 00 00 00"
        );
    }

    #[test]
    fn the_buffer_is_reused() {
        let mut c = Cdr::new();
        c.start().f64_seq(&[1.0; 64]);
        let cap = c.buf.capacity();
        c.start().f64_seq(&[2.0; 64]);
        assert_eq!(c.buf.capacity(), cap);
        assert_eq!(c.bytes().len(), 4 + 4 + 4 + 64 * 8);
    }
}
