<!-- This file defines a series of luminaire instances
	 to be tested for consistency. This is done using the 
	 testcase 'test_chisquare' -->
<scene version="0.3.0">
	<!-- Test the constant luminaire -->
	<phase type="constant"/>
</scene>
