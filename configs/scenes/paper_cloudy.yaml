# The cloudy scene at the paper's scale ([P] Sec. V-A: 110 minutes per condition).
base: cloudy
name: paper_cloudy
seconds: 6600.0
