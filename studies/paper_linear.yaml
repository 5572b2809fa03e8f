# Paper Figs. 5-7: linear unbalance response at supports 1-3 (unbalance at the 6th mass, c6).
# Run: rotordesign run studies/paper_linear.yaml --out results/paper
study: paper_linear
description: >-
  Linear (no SFD, no cubic support) unbalance response 2000-5000 rpm at the three supports;
  the paper's peak levels (gap choices) and the §5.1 peak order are in results/paper/README.md.
model: paper_rotor.yaml
analysis:
  type: unbalance
  speed_range_rpm: [2000, 5000]
  n_speeds: 601            # 5 rpm steps; the peaks are refined between grid points
outputs: {nodes: [support1, support2, support3], figures: true}
