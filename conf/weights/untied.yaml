# Separate encoder and decoder GRUs (the paper's "Untied (MA)" row).
tied: false
