// Runs at the end of the episode page, once the parser has reached the bulky data (episode.js:
// decode the per-tick streams, draw the plots, finish the page's self-check).
SC.episodeLate();
