# What the node is doing, published on ~/status.
string phase          # idle, blending, signing, returning or fault
uint64 request_id     # request in progress (0: none)
string sign           # sign playing ("" when none)
uint32 sign_index     # its position in the request, from 0
float64 progress      # through the request, 0..1
float64 tracking_error  # largest |position - reference| this tick (rad)
string fault          # last fault ("" when none)
