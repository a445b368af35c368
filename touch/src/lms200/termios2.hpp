// Arbitrary serial rates through the Linux termios2 interface (BOTHER). Kept in its own translation
// unit because <asm/termbits.h> cannot share one with <termios.h>.
#pragma once

namespace fog::touch::detail {

// Sets input and output rate of `fd` to `baud` with TCSETS2/BOTHER; false when the driver refuses.
bool set_baud_termios2(int fd, int baud);
// The output rate of `fd` read with TCGETS2 (works for B* and BOTHER rates); 0 when unknown.
int get_baud_termios2(int fd);

}  // namespace fog::touch::detail
