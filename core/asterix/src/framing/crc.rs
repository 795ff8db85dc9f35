//! CRC-16/X.25, the HDLC frame check sequence (ISO/IEC 13239): reflected polynomial 0x1021 (0x8408 reflected),
//! initial value 0xFFFF, final XOR 0xFFFF.

const REFLECTED_POLYNOMIAL: u16 = 0x8408;
const INITIAL: u16 = 0xffff;

/// The register after running the CRC over data followed by its own FCS (sent low byte first): a frame is good
/// when this comes out.
pub const CRC16_X25_RESIDUE: u16 = 0xf0b8;

/// One byte at a time is 8 shifts; the table does them at once.
static TABLE: [u16; 256] = {
    let mut table = [0u16; 256];
    let mut byte = 0;
    while byte < 256 {
        let mut register = byte as u16;
        let mut bit = 0;
        while bit < 8 {
            register = if register & 1 != 0 {
                (register >> 1) ^ REFLECTED_POLYNOMIAL
            } else {
                register >> 1
            };
            bit += 1;
        }
        table[byte] = register;
        byte += 1;
    }
    table
};

/// Runs the CRC register over `bytes` (no final XOR).
pub(crate) fn update(register: u16, bytes: &[u8]) -> u16 {
    bytes.iter().fold(register, |register, &byte| {
        (register >> 8) ^ TABLE[usize::from((register as u8) ^ byte)]
    })
}

/// The register over `bytes` from the initial value, without the final XOR (compare with the residue).
pub(crate) fn register_of(bytes: &[u8]) -> u16 {
    update(INITIAL, bytes)
}

/// The CRC-16/X.25 of `bytes`: the FCS to send (low byte first).
pub fn crc16_x25(bytes: &[u8]) -> u16 {
    !register_of(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_value_of_the_catalogue() {
        assert_eq!(crc16_x25(b"123456789"), 0x906e);
    }

    #[test]
    fn data_followed_by_its_fcs_leaves_the_residue() {
        let fcs = crc16_x25(b"123456789").to_le_bytes();
        assert_eq!(update(register_of(b"123456789"), &fcs), CRC16_X25_RESIDUE);
    }
}
