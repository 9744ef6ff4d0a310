# Book (1976) design study, five-element model (Fig. 7): the 8 kg and 4 kg masses smeared
# into the outer link's density, r = 0.04 m. `flexdyn run examples/book_arm_five.yaml --out
# out/five` gives the Bode diagram of the tip deflection to a tip force (Fig. 7a), the samples
# of the frequency response arranged for the FFT (Fig. 7b) and the impulse response (Fig. 7c).
# Assumptions as in book_arm_controlled.yaml; the five elements are: base joint | 0.35 m tube |
# 0.35 m tube carrying 8 + 4 kg (density 2700 + 12 kg / (0.35 m x A)) | 0.35 m tube carrying
# the 1 kg plate | 10 kg payload. Tube area A = pi (0.04^2 - 0.036^2) = 9.5504e-4 m^2, so the
# smeared densities are 2700 + 35900 = 38600 and 2700 + 2992 = 5692 kg/m^3.
name: book_arm_5el
boundary: {left: pinned, right: free}
elements:
  - {type: joint, to: ground, controller: {rigid_pd: {frequency_hz: 10, damping_ratio: 1.0}}}
  - {type: timoshenko_beam, length: 0.35, kelvin_voigt: 1.0e-5,
     section: &tube {shape: tube, outer_radius: 0.04, wall: 0.004},
     material: {E: 70.0e9, G: 26.0e9, density: 2700}}
  - {type: timoshenko_beam, length: 0.35, kelvin_voigt: 1.0e-5, section: *tube,
     material: {E: 70.0e9, G: 26.0e9, density: 38600}}
  - {type: timoshenko_beam, length: 0.35, kelvin_voigt: 1.0e-5, section: *tube,
     material: {E: 70.0e9, G: 26.0e9, density: 5692}}
  - {type: rigid_body, mass: 10.0, inertia_cg: 0.0167, length: 0.10, cg: 0.05}
analyses:
  eigenvalues: {region: "-400:10:-1.3:3000"}
  frf:
    - {input: right:V, output: right:w, omega: "1:6000:4000", log: true}   # Fig. 7a
  impulse:
    - {input: right:V, output: right:w, t_max: 0.4}                         # Figs. 7b, 7c
