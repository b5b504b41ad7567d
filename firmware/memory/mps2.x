/* ARM MPS2 as QEMU's `mps2-an385` (Cortex-M3) and `mps2-an386` (Cortex-M4F):
   4 MB of code memory at 0, 4 MB of RAM at 0x20000000. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
