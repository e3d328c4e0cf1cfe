# Sourced by the GPU scripts. mps_start LOG starts the CUDA MPS control daemon, so that the
# kernels of several processes run side by side on the card, and sets mps=1 when it answers
# (mps=0 where there is no MPS or it does not start; its messages go to LOG). mps_stop stops it.
mps_start() {
  mps=0
  if command -v nvidia-cuda-mps-control >/dev/null && nvidia-cuda-mps-control -d 2>>"$1"; then
    sleep 1; echo get_server_list | nvidia-cuda-mps-control >>"$1" 2>&1 && mps=1
  fi
}
mps_stop() {
  if [ "${mps:-0}" -eq 1 ]; then echo quit | nvidia-cuda-mps-control; fi
  mps=0
}
