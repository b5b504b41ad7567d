/* BBC micro:bit v1 (nRF51822, Cortex-M0) as QEMU's `microbit` machine:
   256 KB of flash at 0, 16 KB of RAM at 0x20000000. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   : ORIGIN = 0x20000000, LENGTH = 16K
}
