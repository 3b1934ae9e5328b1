# How one sign of a performance went.
string sign           # sign name
string controller     # what played it: "policy" (its learned ONNX policy) or "retarget"
float64 score         # sum of the per-step imitation rewards while it played (the paper's score)
uint32 steps          # physics steps it took (240 per second)
float64 mean_reward   # score / steps, in [0, 1]
