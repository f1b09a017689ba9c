echo bench: nothing yet
