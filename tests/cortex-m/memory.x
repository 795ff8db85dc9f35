/* ARM MPS2 AN386 (Cortex-M4) as QEMU's mps2-an386 models it: 4 MiB SSRAM for code at 0, 4 MiB data SSRAM at
   0x20000000. The program and its data must fit what a radar-site processor has; main prints what it uses. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
