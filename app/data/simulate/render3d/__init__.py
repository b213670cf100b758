"""Photos of the ICT Face Model Light's 3-D heads, with exact landmarks, for training the landmarker."""
