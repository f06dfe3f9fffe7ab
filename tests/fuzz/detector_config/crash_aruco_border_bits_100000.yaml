marker_border_bits: 100000
